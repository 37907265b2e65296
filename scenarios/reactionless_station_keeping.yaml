# The reactionless maneuver of reactionless_emulated.yaml (the tip travels 0.3 m, joints
# planned in the reaction null space, emulated servos) on the actuated FSS with base station
# keeping (issue 17, docs/CONTROL.md): the planner leaves only the servo lag's reaction, and the
# thrusters and the wheel take it out, on the streamed motion capture.
name: reactionless_station_keeping
description: reactionless travel of 0.3 m with the emulated servos, base held by station keeping
testbed: models/fss_marsman_actuated.yaml
bearing: ideal
integrator: RK4
timestep: 0.0005
seed: 9
devices:
  servo: emulated
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}
initial:
  q_deg: {A: 20, B: 40, C: 50, D: 30}
reactionless:
  goal: {travel: 0.3}
  start: 0.5
  settle: 1.0
  max_speed: 0.2
  max_accel: 0.4
control:
  mocap: {rate_hz: 100, latency: 0.01, markers: [base]}
  station_keeping: {rate_hz: 10, bandwidth: 1.0, damping: 0.9, yaw_bandwidth: 1.0, yaw_damping: 0.9}
outputs:
  state_every: 10
