# Designed kinematic calibration campaign (docs/CALIBRATION.md, "Experiment design"):
# 30 poses chosen for information on the calibration parameters (A-optimal on the offsets, base poses
# marginalized) of models/fss_marsman_nominal.yaml,
# within the joints' reach less the margin; each visited by moving the joints in turn,
# then a capture at rest (VICON noise as below, plus the telemetry's joint readings).
# Poses ordered to shorten the travel.
# Written by
#   fssim calibrate design --testbed models/fss_marsman_nominal.yaml --truth models/fss_marsman_calibrated.yaml --captures 30 --seed 1 --criterion a-offsets
# Calibrate with
#   fssim calibrate kinematic out/calibration_campaign_designed/captures.csv --testbed models/fss_marsman_nominal.yaml
name: calibration_campaign_designed
description: 30 designed poses of the arm captured at rest with VICON noise
testbed: models/fss_marsman_calibrated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 264
seed: 8

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

commands:
  - {type: move, link: A, start: 1.0, to_deg: 18.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -72.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 80.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -48.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 70.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -57.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 82.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -77.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: C, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -62.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 79.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -75.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 50.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -76.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 81.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -75.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 80.5, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 37.0, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 79.1, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -81.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 79.1, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 74.6, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 73.5, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -79.3, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 80.6, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: C, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -74.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 80.2, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 78.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: 70.8, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: B, delay: 3.0, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: -69.7, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: -67.8, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 81.4, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -61.6, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: A, delay: 3.0, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: B, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: C, delay: 0.3, to_deg: 82.9, speed_deg_s: 40, profile: cosine}
  - {type: move, link: D, delay: 0.3, to_deg: -82.9, speed_deg_s: 40, profile: cosine, capture: true}
  - {type: move, link: D, delay: 3.0, to_deg: 0.0, speed_deg_s: 40, profile: cosine, capture: true}

captures:
  rest: {qvel_tol: 0.001, hold: 0.2, timeout: 2.5}

outputs:
  telemetry: false
  state_every: 100      # 10 Hz rows
