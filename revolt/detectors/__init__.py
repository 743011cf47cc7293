"""Built-in detectors; importing this package registers them."""
from revolt.detectors import semantic, yolo  # noqa: F401
