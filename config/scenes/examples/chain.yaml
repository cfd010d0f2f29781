# 5-link pendulum chain: five 0.3 m, 1 kg rods pinned end to end by revolute joints about
# world y; the first is pinned to the ground at the origin. Released horizontal, at rest.
name: chain
gravity: [0.0, 0.0, -9.81]
bodies:
  - {name: ground, fixed: true}
  - {name: link1, mass: 1.0, inertia: [1.0e-4, 0.0075, 0.0075], position: [0.15, 0.0, 0.0]}
  - {name: link2, mass: 1.0, inertia: [1.0e-4, 0.0075, 0.0075], position: [0.45, 0.0, 0.0]}
  - {name: link3, mass: 1.0, inertia: [1.0e-4, 0.0075, 0.0075], position: [0.75, 0.0, 0.0]}
  - {name: link4, mass: 1.0, inertia: [1.0e-4, 0.0075, 0.0075], position: [1.05, 0.0, 0.0]}
  - {name: link5, mass: 1.0, inertia: [1.0e-4, 0.0075, 0.0075], position: [1.35, 0.0, 0.0]}
joints:
  - {name: j1, type: revolute, body1: ground, body2: link1, point: [0.0, 0.0, 0.0], axis: [0, 1, 0], stiffness: 1.0e7, span: 0.05}
  - {name: j2, type: revolute, body1: link1, body2: link2, point: [0.3, 0.0, 0.0], axis: [0, 1, 0], stiffness: 1.0e7, span: 0.05}
  - {name: j3, type: revolute, body1: link2, body2: link3, point: [0.6, 0.0, 0.0], axis: [0, 1, 0], stiffness: 1.0e7, span: 0.05}
  - {name: j4, type: revolute, body1: link3, body2: link4, point: [0.9, 0.0, 0.0], axis: [0, 1, 0], stiffness: 1.0e7, span: 0.05}
  - {name: j5, type: revolute, body1: link4, body2: link5, point: [1.2, 0.0, 0.0], axis: [0, 1, 0], stiffness: 1.0e7, span: 0.05}
effects: [gravity, joints]
solver:
  output_rate: 500.0
  energy_bound: 0.05
