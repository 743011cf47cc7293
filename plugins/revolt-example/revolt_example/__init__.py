"""revolt-example: a minimal ReVoLT plugin (the ``example_random`` reasoner)."""


def register() -> None:
    """Entry point of the ``revolt.plugins`` group: register this plugin's classes."""
    from revolt_example import reasoner  # noqa: F401  (the decorator registers)
