# Wheels bolted to servo-hydraulic posts (no contact): the cheap scene for developing rig
# controllers and drive files against the posts' servo loops (docs/hydraulics.md,
# docs/drive-iteration.md). Expanded by nposts_sim.rig.vehicle.
name: rig_bolted_hydraulic
rig:
  variant: bolted
  harness: false
  posts: hydraulic
