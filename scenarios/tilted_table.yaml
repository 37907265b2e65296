# Drift on a tilted table: the granite is 50 microradians off level, downhill 30 deg from I x.
# The whole system slides downhill with a = g sin(50 urad) ~ 0.49 mm/s^2 (about 0.2 m in 30 s),
# while joint A makes one out-and-back move half-way. Captures every 10 s show the drift.
name: tilted_table
description: 50 urad table tilt; the system drifts downhill while the arm moves
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 30
seed: 1
devices:
  table_tilt: {angle_urad: 50, direction_deg: 30}

commands:
  - {type: move, link: A, start: 12.0, to_deg: 40, speed_deg_s: 20, profile: cosine}
  - {type: move, link: A, delay: 1.0, to_deg: 0, speed_deg_s: 20, profile: cosine}

captures:
  times: [0.0, 10.0, 20.0, 30.0]

outputs:
  state_every: 10
