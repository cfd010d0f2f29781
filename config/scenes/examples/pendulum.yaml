# Compound pendulum: a 1 kg bob on a massless-looking arm, pinned to the ground by a
# revolute joint about the world y axis, released from rest with its CG horizontal (90 deg).
# Closed-form period: T = 4 sqrt(J / (m g L)) K(sin^2(theta0 / 2)), J = m L^2 + I_yy.
name: pendulum
gravity: [0.0, 0.0, -9.81]          # m/s^2
bodies:
  - name: ground
    fixed: true                      # a fixed body: mass/inertia not needed
  - name: bob
    mass: 1.0                        # kg
    inertia: [0.02, 0.02, 0.02]      # kg m^2 about the CG, body axes (principal)
    position: [0.5, 0.0, 0.0]        # m, CG in the world: L = 0.5 m from the pivot
joints:
  - name: pivot
    type: revolute
    body1: ground
    body2: bob
    point: [0.0, 0.0, 0.0]           # m, world, at the initial configuration
    axis: [0.0, 1.0, 0.0]            # world, unit (normalised if not)
    stiffness: 1.0e8                 # N/m per pin (penalty)
    span: 0.1                        # m, distance between the revolute's two pins
solver:
  output_rate: 1000.0                # Hz
