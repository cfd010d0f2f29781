# All twelve pans flat (no stops, no rails).
name: rig_flat_pans
rig:
  variant: contact
  pans: flat
  harness: false
