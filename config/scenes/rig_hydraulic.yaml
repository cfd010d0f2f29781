# The reference vehicle on the 12-post rig with servo-hydraulic posts (config/hydraulics.yaml):
# every effect of rig_default, and each post's motion comes from its actuator's servo loop,
# valve, oil column and piston (docs/hydraulics.md). Expanded by nposts_sim.rig.vehicle.
name: rig_hydraulic
rig:
  variant: contact        # contact | bolted
  pans: data_sheet        # data_sheet (stops at stations 1,3,4,6) | flat
  harness: false
  posts: hydraulic        # ideal | hydraulic
