# All four joints of the nominal arm commanded together: the ground station sends simultaneous
# velocity steps for 3 s (a step, a ramp and a two-step sequence among them), then a joint-space
# position target brings the arm back to zero with the ground station's proportional loop on
# the telemetry (10 Hz, gain 1.5/s, at most 15 deg/s).
name: all_joints
description: all joints together; velocity steps, then a closed-loop position target back to zero
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 12
seed: 1

commands:
  - {type: step, link: A, start: 0.5, duration: 3, velocity_deg_s: 10}
  - {type: step, link: B, start: 0.5, duration: 3, velocity_deg_s: -15}
  - {type: ramp, link: C, start: 0.5, duration: 3, from_deg_s: 0, to_deg_s: 25}
  - {type: sequence, link: D, start: 0.5, steps: [{duration: 1.5, velocity_deg_s: -10}, {duration: 1.5, velocity_deg_s: 20}]}
  - {type: target, start: 4.0, end: 10.0, position_deg: {A: 0, B: 0, C: 0, D: 0}, gain: 1.5, max_speed_deg_s: 15}

captures:
  times: [0.0, 3.5]
  at_rest_after: [10.0]

outputs:
  state_every: 10
