"""Built-in priors; importing this package registers them."""
