# Dynamic calibration campaign (issue 8, docs/CALIBRATION.md): the thesis's calibrated testbed
# as ground truth, 12 single-joint maneuvers (joints in turn, at least 40 deg each), the system
# captured at rest at the start and after every maneuver (VICON with 0.5 mm / 0.05 deg noise):
# consecutive captures are the maneuvers. Targets drawn once with a fixed seed. Input of
# `fssim calibrate dynamic out/calibration_campaign_dynamic/captures.csv --testbed kin.yaml`.
name: calibration_campaign_dynamic
description: 12 single-joint maneuvers of the calibrated arm captured at rest with VICON noise
testbed: models/fss_marsman_calibrated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 96
seed: 12

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

initial:
  q_deg: {A: -3.1, B: 18.9, C: 20.0, D: -42.9}

commands:
  - {type: move, link: A, start: 1.0, to_deg: -78.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: B, delay: 3.0, to_deg: -36.2, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: C, delay: 3.0, to_deg: -56.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 65.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 51.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: B, delay: 3.0, to_deg: 29.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: C, delay: 3.0, to_deg: -15.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: -77.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -70.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: B, delay: 3.0, to_deg: -65.4, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: C, delay: 3.0, to_deg: 77.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 71.5, speed_deg_s: 40, profile: cosine, capture: true}

captures:
  times: [0.0]
  rest: {qvel_tol: 0.001, hold: 0.2, timeout: 2.5}

outputs:
  telemetry: false
  state_every: 100      # 10 Hz rows
