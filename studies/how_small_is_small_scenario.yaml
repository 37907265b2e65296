# The base scenario of studies/how_small_is_small.yaml: each joint of the nominal arm moved in
# turn by +30 deg (cosine profile, 2 s, 0.5 s apart), ideal bearings and ideal servos (without
# their torque limit, below), so that nothing but the arm's reaction moves the base. Four joint
# maneuvers, each from rest to rest: the base's rotation and displacement per maneuver, and how
# far a fixed-base model (one that ignores the reaction) puts the end effector
# (docs/HOW_SMALL_IS_SMALL.md).
name: how_small_is_small
description: each joint in turn +30 deg; the base's reaction per joint maneuver
testbed:
  file: models/fss_marsman_nominal.yaml
  # The servos' torque limit (13 N m) raised: the question is the base's reaction to a given
  # joint path, and a heavy arm on a heavy base cannot follow these maneuvers within 13 N m
  # (the held joints would give way). With the limit out of the way every maneuver is exactly
  # the commanded single-joint move.
  overrides: {link_types: {marsman: {torque_limit: 10000}}}
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 10.5
seed: 1
devices: {servo: ideal}

commands:
  - {type: move, link: A, start: 0.5, to_deg: 30, duration: 2, profile: cosine}
  - {type: move, link: B, delay: 0.5, to_deg: 30, duration: 2, profile: cosine}
  - {type: move, link: C, delay: 0.5, to_deg: 30, duration: 2, profile: cosine}
  - {type: move, link: D, delay: 0.5, to_deg: 30, duration: 2, profile: cosine}

outputs:
  telemetry: false
  captures: false
