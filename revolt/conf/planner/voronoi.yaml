# The paper's online Voronoi local graph (§III-E): window -> DBSCAN -> hulls -> Voronoi vertices/ghosts.
#   revolt-eval planner=voronoi planner.window_steps=50
type: voronoi
window_steps: 30          # frames kept (the paper's fixed-step window)
voxel_m: 0.05             # per-frame 3D voxel down-sampling, metres
scatter_voxel_m: 0.1      # 2D obstacle scatter grid before DBSCAN, metres
stride: 2                 # depth pixels used, every stride-th in each direction
obstacle_min_z_m: 0.1     # obstacle height band, lower end, metres
obstacle_max_z_m: 0.98    # obstacle height band, upper end (robot 0.88 m + margin), metres
eps_m: 0.25               # DBSCAN neighbourhood radius, metres
min_samples: 4            # DBSCAN core-point neighbour count
radius_m: null            # minimum vertex/edge clearance, metres; null = the agent radius
free_resolution_m: 0.1    # cell of the observed-free-area raster, metres
attach_m: 0.5             # objects within this of a clique's hull belong to it, metres
vertex_spacing_m: 0.5     # vertices are thinned to this spacing (highest clearance wins), metres
ghost_spacing_m: 1.0      # ghosts are thinned to this spacing, metres
ghost_max_m: 3.0          # unbounded Voronoi ridges are followed this far, metres
view_min_m: 0.5           # next-best-view distance to a clique's hull, lower end, metres
view_max_m: 2.0           # next-best-view distance to a clique's hull, upper end, metres
dbscan_algorithm: ball_tree  # scikit-learn DBSCAN neighbour search: ball_tree (fastest here) | kd_tree | brute | auto
