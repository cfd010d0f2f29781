# Servo-hydraulic posts (effect "hydraulics"): the default actuator and station, SI units.
# A typical road-simulator post for a ~25 t tracked vehicle (one double-ended, equal-area
# actuator per wheel with a manifold-mounted two-stage servo valve). "choice" = a value picked
# within the typical range for such rigs, reason given; "derivation" = computed from others.
# Frequencies, bandwidth and the hydraulic substep of this set: docs/hydraulics.md.
# derivation: the post envelope the actuator and interlock values below are sized for (the
# reference rig's +-0.150 m, reference-rig "Posts and dishpans"); a post with another stroke
# (rig file envelope.posts) gets half stroke, end cushions and displacement interlock moved by
# the difference: the same margins beyond its envelope (rig/vehicle.py hydraulic_actuators)
sized_for_stroke_m: 0.150
station:
  # choice: the usual industrial HPU pressure for servo-hydraulic test rigs (210 bar)
  supply_pressure_Pa: 21.0e+6
  # choice: return line back-pressure ~3 bar (return filter + cooler)
  return_pressure_Pa: 0.3e+6
  # choice: pump unloading / accumulator time constant of the supply pressure (follow, decay)
  supply_time_constant_s: 0.2
  # choice: the pressure-loss interlock trips below 70 % of the nominal supply while running
  pressure_loss_fraction: 0.7
  # choice: start / stop ramp (supply up or down in the first / second half; command fade)
  ramp_s: 2.0
actuator:
  # derivation: static wheel load ~22 kN (reference-rig: (25000 + 12 x 145) kg x 9.81 / 12 =
  # 21.9 kN) + post 150 kg + piston 30 kg = 23.6 kN = 28 % of A Ps = 84 kN with A = 40 cm^2,
  # leaving the dynamic force for 30 m/s^2 on the post's share of the vehicle
  piston_area_m2: 4.0e-3
  # choice: geometric half stroke, 15 mm beyond the +-0.150 m envelope (reference-rig
  # "Posts and dishpans"); chamber volume at mid-stroke = dead volume + A x half stroke
  half_stroke_m: 0.165
  # choice: ports, manifold and the short hoses between valve and cylinder, per chamber
  dead_volume_m3: 0.3e-3
  # choice: effective bulk modulus of mineral oil with a little entrained air and hose
  # compliance (1.0-1.4 GPa typical; pure oil ~1.6 GPa)
  bulk_modulus_Pa: 1.2e+9
  # choice: 200 l/min at 70 bar total valve drop (35 bar per land), a typical two-stage
  # servo valve size; at the static load pressure (5.9 MPa) full opening gives
  # Q = Kv sqrt((21 - 0.3 - 5.9)/2 MPa) = 4.8e-3 m^3/s -> 1.2 m/s > the 1.0 m/s envelope
  rated_flow_m3ps: 3.333e-3
  rated_pressure_drop_Pa: 7.0e+6
  # choice: ~100 Hz (-90 deg) bandwidth, damping 0.7, second order (two-stage valve data sheets)
  valve_frequency_Hz: 100.0
  valve_damping: 0.7
  valve_order: 2
  # choice: laminar flow below 2 bar across a land (bounds the orifice slope at zero drop)
  laminar_pressure_drop_Pa: 0.2e+6
  # choice: cross-port (piston seal) leakage 2e-13 m^3/s/Pa = 0.07 l/min at 60 bar
  leakage_m3_per_s_Pa: 2.0e-13
  # choice: viscous seal friction, ~6 % of the critical damping of the unloaded oil column
  # (2 sqrt(4.0e7 N/m x 180 kg) = 1.7e5 N s/m); it and the delta-P term damp that mode
  seal_damping_Nspm: 1.0e+4
  # choice: piston and rod of a 40 cm^2, 0.33 m stroke actuator (the post body adds its 150 kg)
  piston_mass_kg: 30.0
  # choice: end cushions start 8 mm beyond the envelope; penalty spring and damper (about
  # critical on the 180 kg piston + platen: 2 sqrt(5e7 x 180) = 1.9e5 N s/m)
  cushion_start_m: 0.158
  cushion_stiffness_Npm: 5.0e+7
  cushion_damping_Nspm: 1.9e+5
  # choice: dump path when the hydraulics are off (both chambers to return, laminar):
  # the post sinks under the static load at about Gd (W/A) / A = 0.07 m/s
  dump_conductance_m3_per_s_Pa: 5.0e-11
  # choice: relief at 110 % of the supply pressure (chamber pressures are clipped there)
  relief_factor: 1.1
servo:
  # choice (tuned on the linearised model, docs/hydraulics.md): proportional gain in valve
  # units per metre of error (full valve at 11 mm error); loop bandwidth ~35 Hz
  kp_per_m: 90.0
  # choice: integral corner at 1 Hz (Ki = 2 pi 1 Hz x Kp): removes the static sag under load
  ki_per_m_s: 565.0
  # choice: no derivative action by default (the delta-P term damps the oil column)
  kd_s_per_m: 0.0
  derivative_filter_s: 1.0e-3
  # derivation: velocity feed-forward = 1 / velocity gain at the static load pressure,
  # 1 / (Kv sqrt(7.4 MPa) / A) = 1 / 1.21 m/s
  kff_s_per_m: 0.82
  # choice (tuned on the linearised model): high-passed delta-P stabilisation, valve units per
  # Pa (1 % valve per 5 bar of dynamic delta-P); larger gains close an unstable loop through
  # the 100 Hz valve. High-pass corner 1 / (2 pi 0.05 s) = 3.2 Hz; 0 s = plain delta-P
  kdp_per_Pa: 2.0e-8
  dp_highpass_s: 0.05
  # choice: anti-windup clamp of the integral term, valve units
  integrator_limit: 0.5
interlocks:
  # choice: 5 mm beyond the +-0.150 m envelope, 3 mm before the end cushions (armed while
  # running; a stopped post rests on its lower cushion, beyond it)
  displacement_limit_m: 0.155
  # choice: following error (setpoint - displacement) limit while running (displacement level)
  error_limit_m: 0.025
