"""Built-in simulators; importing this package registers them."""
from revolt.simulators import prochouse  # noqa: F401  (registers "prochouse")
