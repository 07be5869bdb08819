"""gaitstack-planner-rrt: RRT-family planning on occupancy maps, DWA following, mapped worlds."""
