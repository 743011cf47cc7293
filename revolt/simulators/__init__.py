"""Built-in simulators; importing this package registers them."""
