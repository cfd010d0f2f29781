# Lab twin: a stand-in for "the vehicle as the lab measured it" (synthetic reference data,
# see bags/README.md). rig_default + the safety harness + per-arm torsion-bar stiffness and
# damping factors (nposts_sim/rig/vehicle.py, rig.lab_twin) with about 8 % left/right
# asymmetry: left = 1.04 x spread, right = 0.96 x spread (order L1..L6, R1..R6).
# Used by nposts_sim/rig/lab_twin.py to generate bags/; NOT a calibrated model.
name: lab_twin
rig:
  variant: contact
  pans: data_sheet
  harness: true
  lab_twin:
    #                 L1     L2     L3     L4     L5     L6     R1     R2     R3     R4     R5     R6
    stiffness_factor: [1.040, 1.061, 1.019, 1.050, 1.030, 1.040, 0.960, 0.979, 0.941, 0.970, 0.950, 0.960]
    damping_factor:   [1.040, 1.019, 1.061, 1.030, 1.050, 1.040, 0.960, 0.941, 0.979, 0.950, 0.970, 0.960]
