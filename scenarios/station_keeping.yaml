# Station keeping (issue 17, docs/CONTROL.md): the actuated FSS holds its start pose with its
# eight cold-gas thrusters (0.15 N each) and its reaction wheel (0.1 N m, 6000 rpm) while the
# arm moves each joint in turn, 20 deg out and back at 3 deg/s peak (cosine profiles), through
# the full device emulation. The loop sees only what the lab sees: the base pose from a 100 Hz
# VICON stream (10 ms latency, 0.5 mm / 0.05 deg noise) and the joints from the 10 Hz telemetry
# (the arm's reaction fed forward through the analytic model).
name: station_keeping
description: base held by thrusters and wheel while each joint moves 20 deg out and back at 3 deg/s
testbed: models/fss_marsman_actuated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 112
seed: 17

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

initial:
  q_deg: {A: 0, B: 30, C: 30, D: 30}

commands:   # cosine profiles: 20 deg in 13.3 s (peak 3 deg/s), 0.5 s between moves
  - {type: move, link: A, start: 1.0, to_deg: 20, speed_deg_s: 3, profile: cosine}
  - {type: move, link: A, delay: 0.5, to_deg: 0, speed_deg_s: 3, profile: cosine}
  - {type: move, link: B, delay: 0.5, to_deg: 50, speed_deg_s: 3, profile: cosine}
  - {type: move, link: B, delay: 0.5, to_deg: 30, speed_deg_s: 3, profile: cosine}
  - {type: move, link: C, delay: 0.5, to_deg: 50, speed_deg_s: 3, profile: cosine}
  - {type: move, link: C, delay: 0.5, to_deg: 30, speed_deg_s: 3, profile: cosine}
  - {type: move, link: D, delay: 0.5, to_deg: 50, speed_deg_s: 3, profile: cosine}
  - {type: move, link: D, delay: 0.5, to_deg: 30, speed_deg_s: 3, profile: cosine}

control:
  mocap: {rate_hz: 100, latency: 0.01, markers: [base]}
  station_keeping:
    rate_hz: 10
    bandwidth: 1.0
    damping: 0.9
    yaw_bandwidth: 1.0
    yaw_damping: 0.9
    feedforward: telemetry

outputs:
  state_every: 10       # 100 Hz rows

render:     # oblique, the plumes of the firing thrusters: the largest drift and the run's end
  - {kind: still, name: oblique, times: auto, camera: oblique, width: 640, height: 480}
  - {kind: sheet, name: sheet, camera: oblique, frames: 8, columns: 4, width: 1280, height: 480}
