# Joint trajectory tracking on top of the firmware's velocity loop (issue 17, docs/CONTROL.md):
# the ground station closes each joint of the default maneuver (each joint to 30 deg and back
# at 30 deg/s peak) on the 10 Hz telemetry, sending the trajectory's rate plus a correction,
# with the full servo emulation (Copley velocity loop, acceleration limits, encoders). The
# summary gives each joint's tracking error by the telemetry and by the true state.
name: joint_tracking
description: the default maneuver closed on telemetry at 10 Hz with the emulated servos
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 20
seed: 1

devices:
  servo: emulated

commands:   # as scenarios/default.yaml
  - {type: move, link: A, start: 0.5, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: B, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: C, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: D, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: A, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: B, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: C, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: D, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}

control:
  joint_tracking: {gain: 2.0, max_speed_deg_s: 45}

outputs:
  state_every: 10
