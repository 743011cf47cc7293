# Accumulated occupancy grid + frontiers (frontiers = ghosts, lattice cells = vertices, blobs = cliques).
#   revolt-eval planner=grid
type: grid
resolution_m: 0.05        # grid cell, metres
size_m: 16.0              # initial grid side (it grows with what is seen), metres
voxel_m: 0.05             # per-frame 3D voxel down-sampling, metres
stride: 2                 # depth pixels used, every stride-th in each direction
obstacle_min_z_m: 0.1     # obstacle height band, lower end, metres
obstacle_max_z_m: 0.98    # obstacle height band, upper end (robot 0.88 m + margin), metres
radius_m: null            # clearance of vertices and frontiers, metres; null = the agent radius
vertex_spacing_m: 0.5     # lattice spacing of the vertices, metres
min_frontier_cells: 5     # smaller frontier clusters are dropped, cells
attach_m: 0.5             # objects within this of an obstacle blob belong to it, metres
object_window_steps: 500  # detections fused into objects over this many steps
