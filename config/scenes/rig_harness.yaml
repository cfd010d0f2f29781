# Default rig with the loose safety harness from the hull roof to the ceiling.
name: rig_harness
rig:
  variant: contact
  pans: data_sheet
  harness: true
