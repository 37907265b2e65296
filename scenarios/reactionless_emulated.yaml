# The reactionless maneuver of reactionless_travel.yaml with the full servo emulation (Copley
# velocity loop, acceleration limits, encoder quantization): the joints lag the 10 Hz commands,
# each by its own load, so some base motion remains; the summary reports it next to the naive
# move. See docs/REACTIONLESS.md.
name: reactionless_emulated
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.0005
devices:
  servo: emulated
initial:
  q_deg: {A: 20, B: 40, C: 50, D: 30}
reactionless:
  goal: {travel: 0.3}
  start: 0.5
  settle: 1.0
  max_speed: 0.2
  max_accel: 0.4
outputs:
  state_every: 10
