# Segmented track data (issue 18, docs/track.md). The reference vehicle's data sheet has no
# track (the paper tests it with the track removed), so every value here is a stated choice
# of the order of a single-pin steel track for a vehicle of this class (about 27 t, 0.6 m road
# wheels), not a measured value. SI units.
shoe:
  mass_kg: 17.0          # choice: single-pin steel shoe with rubber pad, 15-20 kg in this class
  pitch_m: 0.152         # choice: pin-to-pin pitch (6 in), common for vehicles of this size
  width_m: 0.38          # choice: shoe width
  thickness_m: 0.05      # choice: ground face to top face; inertia as a solid box of these sizes
pin:
  stiffness_N_per_m: 2.0e7   # choice: penalty stiffness of each of the revolute joint's two pins
                             #  (stiff against the pad's 2.5e6 N/m, gap 0.4 mm at the shoe's
                             #  design load)
  span_m: 0.30               # choice: spacing of the two pins across the shoe (< width)
ground_contact:
  points_along: 3            # choice: points on the ground face, along x
  points_across: 4           # choice: across y (12 points per shoe)
  design_load_N: 5000.0      # choice: the load one shoe on the ground carries: the vehicle's
                             #  weight (262 kN, 12 x 21.86 kN, config/vehicle.yaml) over about
                             #  52 shoes on the ground (2 x 26: ~4 m ground length / 0.152 m)
  deflection_m: 0.002        # choice: pad + ground compliance at the design load
  damping_ratio: 0.1         # as the wheel-pan contact (config/vehicle.yaml contact)
  friction_coefficient: 0.6  # as the wheel-pan contact: steel/rubber on a hard surface
  stick_m: 1.0e-3            # as the wheel-pan contact
  slip_speed_mps: 0.5        # as the wheel-pan contact
