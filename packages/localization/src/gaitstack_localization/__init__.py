"""gaitstack-localization: a 2D laser scanner and localisation on occupancy maps."""
