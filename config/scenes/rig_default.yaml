# The reference vehicle on the 12-post rig with every effect the set-up has:
# wheels resting on the dishpans (contact + asperity friction), torsion bars with damping,
# friction and stops, gravity. Expanded by nposts_sim.rig.vehicle.
name: rig_default
rig:
  variant: contact        # contact | bolted
  pans: data_sheet        # data_sheet (stops at stations 1,3,4,6) | flat
  harness: false
