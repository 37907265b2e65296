# The default maneuver on the actuated FSS without station keeping: the base moves as momentum
# conservation makes it (thrusters closed, wheel idle), beside station_keeping_default.yaml.
name: station_keeping_default_off
description: the default maneuver on the actuated FSS, station keeping off
testbed: models/fss_marsman_actuated.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 40            # as station_keeping_default.yaml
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


outputs:
  state_every: 10
