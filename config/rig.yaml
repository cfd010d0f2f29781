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
  # (the jounce and rebound stops, 0 and 60 deg, are config/vehicle.yaml `stops`, with their
  # stiffness and damping: one place)

wheel:
  # source: reference-rig "Bodies" (road wheel, dual)
  radius_m: 0.35

pans:
  # Positions: derived, not stored. Data sheet "Posts and dishpans": each pan centred under its
  # wheel's static contact point; nposts_sim/rig/excitations.py (rig_config) computes them from
  # the values above: x = pivot_x - length cos(rest) (1.9492597 .. -1.9507403 m), y = pivot_y,
  # plate top (undeflected) z = pivot_z - length sin(rest) - wheel radius = -1.0025 m.
  # source: reference-rig "Posts and dishpans" (stations 1,3,4,6 stops + rails; 2,5 flat); paper s7
  # (one list for both sides; sides that differ: kinds: {left: [...], right: [...]})
  kinds: [stops, flat, stops, stops, flat, stops]
  # source: reference-rig "Posts and dishpans" (steel plate 0.90 m (x) by 0.40 m (y))
  size_x_m: 0.90
  size_y_m: 0.40
  # source: reference-rig "Posts and dishpans" (cylindrical stops across the pan, on the plate)
  stop_radius_m: 0.04
  # source: reference-rig "Posts and dishpans", corrected data sheet: centres at x = +-0.27 m
  # (was +-0.26 m): a wheel at rest (10 mm static deflection) is about 21 mm of fore-aft travel
  # from each stop, reached at about 6 deg of arm motion (0.405 m x sin 30 deg = 3.5 mm/deg)
  stop_offset_x_m: 0.27                   # stop axes at x = +-0.27 m from the pan centre
  # source: reference-rig "Posts and dishpans" (side guard rails, vertical plates)
  rail_height_m: 0.12
  rail_offset_y_m: 0.17                   # rails at y = +-0.17 m from the pan centre line

envelope:
  # every post's limits; a rig whose posts differ (a 7-post rig's aero actuators) overrides
  # any of them per post: `posts: {L1: {stroke_m: 0.10, speed_mps: 0.5}}` (rig/layout.py)
  # source: reference-rig "Posts and dishpans" (post envelope, lab rig safety limits)
  stroke_m: 0.150                         # +-150 mm about mid-stroke (zero command)
  speed_mps: 1.0
  accel_mps2: 30.0
