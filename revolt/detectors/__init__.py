"""Built-in detectors; importing this package registers them."""
