# The default scenario's maneuver (each joint to 30 deg and back at 30 deg/s peak) on the
# actuated FSS with station keeping on (docs/CONTROL.md). The arm's reaction here is ten times
# what the thrusters (2 x 0.15 N per direction) and the wheel (0.1 N m, 0.63 N m s) can absorb:
# both saturate, and the base excursion is bounded by those limits; beside
# station_keeping_default_off.yaml (the same run without the loop) it shows how much they hold.
name: station_keeping_default
description: the default maneuver with station keeping; thrusters and wheel saturate
testbed: models/fss_marsman_actuated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 40            # 20 s of maneuver, 20 s to come back
seed: 1

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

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
  mocap: {rate_hz: 100, latency: 0.01, markers: [base]}
  station_keeping: {rate_hz: 10, bandwidth: 1.0, damping: 0.9, yaw_bandwidth: 1.0, yaw_damping: 0.9}

outputs:
  state_every: 10
