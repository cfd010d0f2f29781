# Free asymmetric rigid body (principal moments 1 : 2 : 3 kg m^2), no gravity, no joints,
# spun about its intermediate (y) axis with a small perturbation: the Dzhanibekov flip.
# No element limits the time step, so solver.dt must be given.
name: tumbling_body
gravity: [0.0, 0.0, 0.0]
bodies:
  - name: tbar
    mass: 1.0
    inertia: [1.0, 2.0, 3.0]         # kg m^2, principal, body frame
    angular_velocity: [0.001, 5.0, 0.001]   # rad/s, BODY frame
solver:
  dt: 1.0e-3                         # s (omega dt = 5e-3)
  output_rate: 100.0
