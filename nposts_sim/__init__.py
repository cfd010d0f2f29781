"""Virtual N-post shaker rig for a tracked vehicle."""
