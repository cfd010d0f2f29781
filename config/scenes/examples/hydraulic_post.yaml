# One servo-hydraulic post carrying a rigid mass (no vehicle): the single-actuator scene of
# test/core/test_hydraulics.py. The post body (platen + dishpan + a 350 kg mass bolted on it)
# is a prescribed body whose motion comes from the actuator (config/hydraulics.yaml).
name: hydraulic_post
bodies:
  - name: post
    mass: 500.0
    inertia: [10.0, 10.0, 10.0]
prescribed:
  - body: post
    axis: [0, 0, 1]
    motion: {type: external}
hydraulics:
  actuators:
    - body: post
solver:
  dt: 2.0e-4
  output_rate: 1000.0
