# The thesis's dynamic calibration campaign (Drew 2016, Ch. V.F): single-joint maneuvers, one
# joint at a time, each commanded as a constant velocity over 5 s (the thesis took every
# maneuver as 5 s long), with a VICON capture of base and end effector plus the joint readings
# at rest before the first and after every maneuver. 15 maneuvers cycle over the joints. The
# testbed is the calibrated one (the "true" hardware a calibration from the nominal values
# should recover); the VICON and torque sensor have noise, as in the lab.
name: calibration_campaign
description: 15 single-joint maneuvers of 5 s with captures at rest (thesis Ch. V.F)
testbed: models/fss_marsman_calibrated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 106
seed: 2016
devices:
  torque_sensor: {noise_counts: 2000}
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

commands:   # 2 s between maneuvers to settle and capture
  - {type: move, link: A, start: 0.5, from_deg: 0, to_deg: 30, duration: 5, capture: true}
  - {type: move, link: B, delay: 2, from_deg: 0, to_deg: -40, duration: 5, capture: true}
  - {type: move, link: C, delay: 2, from_deg: 0, to_deg: 45, duration: 5, capture: true}
  - {type: move, link: D, delay: 2, from_deg: 0, to_deg: -30, duration: 5, capture: true}
  - {type: move, link: A, delay: 2, from_deg: 30, to_deg: -20, duration: 5, capture: true}
  - {type: move, link: B, delay: 2, from_deg: -40, to_deg: 25, duration: 5, capture: true}
  - {type: move, link: C, delay: 2, from_deg: 45, to_deg: -35, duration: 5, capture: true}
  - {type: move, link: D, delay: 2, from_deg: -30, to_deg: 40, duration: 5, capture: true}
  - {type: move, link: A, delay: 2, from_deg: -20, to_deg: 45, duration: 5, capture: true}
  - {type: move, link: B, delay: 2, from_deg: 25, to_deg: -50, duration: 5, capture: true}
  - {type: move, link: C, delay: 2, from_deg: -35, to_deg: 20, duration: 5, capture: true}
  - {type: move, link: D, delay: 2, from_deg: 40, to_deg: -45, duration: 5, capture: true}
  - {type: move, link: A, delay: 2, from_deg: 45, to_deg: 0, duration: 5, capture: true}
  - {type: move, link: B, delay: 2, from_deg: -50, to_deg: 0, duration: 5, capture: true}
  - {type: move, link: C, delay: 2, from_deg: 20, to_deg: 0, duration: 5, capture: true}

captures:
  times: [0.0]
  rest: {qvel_tol: 0.002, hold: 0.2, timeout: 1.8}

outputs:
  state_every: 10
