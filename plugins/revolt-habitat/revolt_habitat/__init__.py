"""revolt-habitat: habitat-sim / habitat-lab ObjectNav (MP3D, HM3D) as ReVoLT's ``simulator=habitat``.

Nothing here imports habitat: the entry point registers the class, and habitat is
imported when the simulator is built (an ``ImportError`` with the install command where
it is missing).
"""

__version__ = "0.1.0"


def register() -> None:
    """Entry point of the ``revolt.plugins`` group: register ``simulator=habitat``."""
    from revolt_habitat import simulator  # noqa: F401  (the decorator registers)
