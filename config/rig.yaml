# Reference 12-post rig and the vehicle geometry it needs (SI units, angles in rad).
# Data sheet: /work/shared/reference-rig.md ("reference-rig" below); seed paper:
# Wasfy, O'Kins, Ryan, NDIA GVSETS 2011, section 7 ("paper s7").
# Frames: REP-103, hull frame origin at the hull CG (x forward, y left, z up).
# Degree values from the data sheet are converted to rad here, once; the degree value
# is in the comment.

# source: reference-rig "Frames" + docs/architecture.md conventions (index 0..11)
post_order: [L1, L2, L3, L4, L5, L6, R1, R2, R3, R4, R5, R6]

# source: reference-rig "Test matrix" (lab samples the 12 road-arm angles at 205 samples/s); paper s7
sample_rate_hz: 205.0

stations:                      # index 0..5 = station 1 (front) .. 6 (rear), both sides
  # source: reference-rig "Suspension geometry" (arm pivot, hull frame)
  pivot_x_m: [2.30, 1.52, 0.74, -0.04, -0.82, -1.60]
  # source: reference-rig "Suspension geometry": y = +1.36 (left) / -1.36 (right)
  pivot_y_m: {left: 1.36, right: -1.36}
  # source: reference-rig "Suspension geometry"
  pivot_z_m: -0.45

arm:
  # source: reference-rig "Suspension geometry" (pivot to axle)
  length_m: 0.405
  # source: reference-rig "Suspension geometry": about 30 deg at rest (paper s7: half way between stops)
  rest_angle_rad: 0.5235987755982988      # 30 deg
  # source: reference-rig "Suspension geometry": jounce stop, arm horizontal
  jounce_stop_rad: 0.0                    # 0 deg
  # source: reference-rig "Suspension geometry": rebound stop
  rebound_stop_rad: 1.0471975511965976    # 60 deg

wheel:
  # source: reference-rig "Bodies" (road wheel, dual)
  radius_m: 0.35

pans:
  # source: derivation. Pan centred under the wheel's static contact point (reference-rig
  # "Posts and dishpans"); trailing arm at the 30 deg rest puts the axle
  # 0.405*cos(30 deg) = 0.3507402885 m behind the pivot, so x = pivot_x - 0.3507402885.
  centre_x_m: [1.9492597115, 1.1692597115, 0.3892597115, -0.3907402885, -1.1707402885, -1.9507402885]
  # source: reference-rig "Posts and dishpans" (under the wheel; wheel centre plane at the pivot y)
  centre_y_m: {left: 1.36, right: -1.36}
  # source: derivation, static contact point in the hull frame at rest:
  # pivot_z - 0.405*sin(30 deg) - wheel radius = -0.45 - 0.2025 - 0.35
  contact_z_m: -1.0025
  # source: reference-rig "Posts and dishpans" (stations 1,3,4,6 stops + rails; 2,5 flat); paper s7
  kinds: [stops, flat, stops, stops, flat, stops]
  # source: reference-rig "Posts and dishpans" (steel plate 0.90 m (x) by 0.40 m (y))
  size_x_m: 0.90
  size_y_m: 0.40
  # source: reference-rig "Posts and dishpans" (cylindrical stops across the pan, on the plate)
  stop_radius_m: 0.04
  stop_offset_x_m: 0.26                   # stop axes at x = +-0.26 m from the pan centre
  # source: reference-rig "Posts and dishpans" (side guard rails, vertical plates)
  rail_height_m: 0.12
  rail_offset_y_m: 0.17                   # rails at y = +-0.17 m from the pan centre line

envelope:
  # source: reference-rig "Posts and dishpans" (post envelope, lab rig safety limits)
  stroke_m: 0.150                         # +-150 mm about mid-stroke (zero command)
  speed_mps: 1.0
  accel_mps2: 30.0
