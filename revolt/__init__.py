"""ReVoLT: relational reasoning and Voronoi local graph planning for ObjectNav.

Importing ``revolt`` is light: components register when their kind's package is
imported (:func:`revolt.plugins.import_builtins`), and third-party plugins load
only through :func:`revolt.plugins.load_plugins` (the CLI calls it once).
"""
__version__ = "0.1.0"
