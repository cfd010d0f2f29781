# The excitation test matrix: the paper's Table 1 (38 runs).
# source: reference-rig "Test matrix" section; Wasfy et al. 2011, section 7 and Table 1.
# SI units (amplitudes in m; the mm value is in the comment). Expanded by
# nposts_sim.rig.excitations.matrix_runs() into one RunSpec per (group, frequency).
#
# Harmonic runs (source: reference-rig "Test matrix"): 15 s long, amplitude envelope linear
# from 0 over the first 3 s and linear back to 0 over the last 3 s.
# Ramp runs (source: reference-rig "Test matrix"): up by the amplitude in rise_s with a C2
# quintic smoothstep, dwell_s at the top, down in rise_s.
# lead_s / tail_s are OUR choice (not in the paper): 0.5 s of zero command before the rise so
# the first samples show the settled state, and 3.0 s of zero command after the fall so the
# arms settle again (the suspension's damping curve makes the transient die within ~1-2 s).
# Ramp total duration = lead_s + rise_s + dwell_s + rise_s + tail_s = 8.9 s.

expected_runs: 38

harmonic_defaults:
  duration_s: 15.0      # source: reference-rig "Test matrix" (paper: "about 15 sec")
  env_ramp_s: 3.0       # source: reference-rig "Test matrix" (first/last 3 s ramp the amplitude)

ramp_defaults:
  rise_s: 0.2           # source: Table 1 "Ramp Duration (sec)" 0.2
  dwell_s: 5.0          # source: paper s7 "the actuators dwell for 5 sec"
  lead_s: 0.5           # our choice, see above
  tail_s: 3.0           # our choice, see above

groups:                 # one entry per row of Table 1
  - {kind: pitch, amplitude_m: 0.040, freqs_hz: [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4]}        # 40 mm
  - {kind: pitch, amplitude_m: 0.060, freqs_hz: [1.1, 1.2]}                                           # 60 mm
  - {kind: pitch, amplitude_m: 0.070, freqs_hz: [0.6, 0.7, 0.8, 0.9, 1.0]}                            # 70 mm
  - {kind: shake, amplitude_m: 0.040, freqs_hz: [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5]}   # 40 mm
  - {kind: shake, amplitude_m: 0.070, freqs_hz: [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5]}   # 70 mm
  - {kind: ramp_pitch, amplitude_m: 0.090}                                                            # 90 mm, front up
  - {kind: ramp_shake, amplitude_m: 0.090}                                                            # 90 mm
