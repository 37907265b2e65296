# End-effector tracking with the base free (issue 17, docs/CONTROL.md): the tip of link D
# follows a 0.2 m straight line in 20 s (cosine timing) through resolved-rate control on the
# planar generalized Jacobian of the analytic model, closed at the ground station's 10 Hz on the
# streamed motion capture (100 Hz, 10 ms latency, 0.5 mm / 0.05 deg noise) of the end effector
# and the base. No base actuator acts: the base moves as momentum conservation makes it, and the
# summary reports that motion beside the end-effector error (true state and motion capture).
name: ee_tracking
description: link D's tip along a 0.2 m line in 20 s, base free, resolved rate on the mocap
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
seed: 17

devices:
  mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}

initial:
  q_deg: {A: 20, B: 40, C: 50, D: 30}

control:
  mocap: {rate_hz: 100, latency: 0.01, markers: [base, D]}
  end_effector:
    link: D
    sensor: mocap
    line: {start: 1.0, duration: 20, length: 0.2, direction_deg: -90}
    gain: 1.0
    settle: 2.0

outputs:
  state_every: 10
