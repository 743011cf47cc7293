"""Built-in planners; importing this package registers them."""
