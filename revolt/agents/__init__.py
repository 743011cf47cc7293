"""Built-in agents; importing this package registers them."""
