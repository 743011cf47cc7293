"""Built-in controllers; importing this package registers them."""
from revolt.controllers import astar, oracle  # noqa: F401
