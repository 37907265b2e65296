# Reactionless maneuver: the end effector of the 4-link MARSMAN arm travels 0.3 m along the
# reactionless curve through its start configuration while the base stays put; `fssim
# reactionless` also runs the naive move (straight joint-space interpolation to the same end
# configuration, same ticks) for comparison. Ideal servos: the joints follow the 10 Hz
# commands exactly, so what base motion remains is the planner's. See docs/REACTIONLESS.md.
name: reactionless_travel
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
devices:
  servo: ideal
initial:
  q_deg: {A: 20, B: 40, C: 50, D: 30}
reactionless:
  goal: {travel: 0.3}       # [m] along the curve; + = the end effector starts toward +y
  start: 0.5                # [s]
  settle: 1.0               # [s] after the move
  max_speed: 0.2            # [rad/s]
  max_accel: 0.4            # [rad/s^2]
outputs:
  state_every: 10
render:
  - kind: video
    name: video
    camera: top
    width: 480
    height: 360
    fps: 10
    overlays: {time: true, base_trail: true, ee_trail: true}
  - {kind: still, name: oblique, times: auto, camera: oblique, width: 640, height: 480}
