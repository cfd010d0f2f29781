# Spring-mass-damper: a 2 kg slider on a prismatic joint along world x, tied to the ground
# by a truss spring-damper (k = 800 N/m, c = 4 N s/m: omega_n = 20 rad/s, zeta = 0.05).
# Gravity off. The slider starts at the spring's free length moving at 0.5 m/s.
name: spring_mass
gravity: [0.0, 0.0, 0.0]
bodies:
  - name: ground
    fixed: true
  - name: slider
    mass: 2.0                        # kg
    inertia: [0.01, 0.01, 0.01]      # kg m^2
    position: [0.2, 0.0, 0.0]        # m
    velocity: [0.5, 0.0, 0.0]        # m/s, world
joints:
  - name: rail
    type: prismatic                  # slider moves along axis only, no rotation
    body1: ground
    body2: slider
    point: [0.2, 0.0, 0.0]
    axis: [1.0, 0.0, 0.0]
    stiffness: 1.0e7                 # N/m per pin: omega_pin / omega_n ~ 100
elements:
  - name: spring
    type: truss
    body1: ground
    body2: slider
    point1: [0.0, 0.0, 0.0]          # m, world, attachment on body1
    point2: [0.2, 0.0, 0.0]          # m, world, attachment on body2 (the slider CG)
    stiffness: 800.0                 # N/m
    damping: 4.0                     # N s/m
    # length: omitted -> free length = initial distance (0.2 m)
solver:
  output_rate: 2000.0
