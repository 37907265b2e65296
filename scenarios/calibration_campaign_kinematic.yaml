# Kinematic calibration campaign (issue 8, docs/CALIBRATION.md): the thesis's calibrated
# testbed as ground truth, 30 random poses within the firmware's 85 deg limits (all four joints
# moved to new targets, then a capture at rest: VICON with 0.5 mm / 0.05 deg noise, plus the
# telemetry's joint readings). Targets drawn once with a fixed seed. Input of
# `fssim calibrate kinematic out/calibration_campaign_kinematic/captures.csv --testbed
# models/fss_marsman_nominal.yaml --truth models/fss_marsman_calibrated.yaml`.
name: calibration_campaign_kinematic
description: 30 random poses of the calibrated arm captured at rest with VICON noise
testbed: models/fss_marsman_calibrated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 476
seed: 8

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

commands:
  - {type: move, link: A, start: 1.0, to_deg: -43.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 74.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -59.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 32.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -66.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -40.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 79.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -46.5, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 22.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -6.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -7.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -0.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -49.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 52.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -65.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -42.5, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -76.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -37.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -14.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 64.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -19.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -61.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -38.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 78.7, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -69.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 19.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -19.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 25.7, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -25.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 30.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -0.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 24.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 64.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 13.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -57.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -69.7, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 71.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -1.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -49.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 71.4, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 12.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 36.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 61.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -34.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -22.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 60.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -58.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 42.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -64.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 30.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 32.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 72.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 55.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 0.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -48.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -56.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 4.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 1.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -68.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 64.5, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 1.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 32.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -44.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -41.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -78.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -25.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -37.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -12.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -19.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 53.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 62.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -52.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -16.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -53.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 26.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 76.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -47.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 42.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -32.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -77.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 42.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -25.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -52.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -10.3, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -42.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -14.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -8.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -13.1, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 14.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -33.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -64.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -66.4, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -63.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 3.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -22.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 49.2, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 0.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 33.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 76.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -69.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -77.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -57.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -18.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 11.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 39.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -23.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 74.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -79.5, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 53.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -46.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 60.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -74.7, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 74.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 41.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 78.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 12.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -51.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 75.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -9.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -66.7, speed_deg_s: 40, profile: cosine, capture: true}

captures:
  rest: {qvel_tol: 0.001, hold: 0.2, timeout: 2.5}

outputs:
  telemetry: false
  state_every: 100      # 10 Hz rows
