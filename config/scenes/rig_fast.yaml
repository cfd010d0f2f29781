# The reference vehicle on the rig at the study's faster setting (README, "What accuracy costs
# in time"): 216 contact points per wheel (72 around x 3 across) instead of 576, and the bare
# stable time-step estimate (safety 1.0 instead of 0.8). Measured against the converged
# reference: RMS arm-angle error 0.053 / 0.176 / 0.245 deg (1.7 / 1.0 / 2.2 % of the motion) on
# the gentle shake, the shake on the stops and the ramp, against 0.344 / 0.095 / 0.142 deg for
# rig_default, at about 2.2x its speed (RTF 14-15); the 38-run matrix on 2 workers in 23 s.
# The safety factor is the margin against a step above the stable limit: the 38 runs of the
# matrix are stable with 1.0, other inputs are not measured.
name: rig_fast
rig:
  variant: contact
  contact_points_around: 72
  contact_points_across: 3
solver:
  safety: 1.0
