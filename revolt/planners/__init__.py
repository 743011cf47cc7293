"""Built-in planners; importing this package registers them."""
from revolt.planners import grid, voronoi  # noqa: F401
