"""nposts_sim."""
