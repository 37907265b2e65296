# Joint B of the nominal arm moved alone, positive then negative: out to +45 deg and back, then
# out to -45 deg and back, at a constant 15 deg/s through the full device emulation, with a
# capture at rest after every move. The base reacts to the one joint; each out-and-back returns
# it (a single joint's path is retraced), so the captures after the returns match the start.
name: joint_B
description: joint B alone, +45 deg and back, then -45 deg and back
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 20
seed: 1

commands:
  - {type: move, link: B, start: 0.5, to_deg: 45, speed_deg_s: 15, capture: true}
  - {type: move, link: B, delay: 1.5, to_deg: 0, speed_deg_s: 15, capture: true}
  - {type: move, link: B, delay: 1.5, to_deg: -45, speed_deg_s: 15, capture: true}
  - {type: move, link: B, delay: 1.5, to_deg: 0, speed_deg_s: 15, capture: true}

captures:
  times: [0.0]
  rest: {qvel_tol: 0.002, hold: 0.2, timeout: 1.4}

outputs:
  state_every: 10
