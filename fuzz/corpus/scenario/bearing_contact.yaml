# The contact bearing model next to the ideal one (this file and bearing_ideal.yaml run the
# same commands): here the contact model, base on a free joint with gravity, every air pad a
# frictionless contact with the table (the table carries the weight, as real air bearings do).
name: bearing_contact
description: contact bearing model (frictionless pads on the table); same commands as bearing_ideal
testbed: models/fss_marsman_nominal.yaml
bearing: contact
integrator: RK4
timestep: 0.001
duration: 10
seed: 1

commands:
  - {type: move, link: A, start: 0.5, to_deg: 40, speed_deg_s: 20, profile: cosine}
  - {type: move, link: C, start: 1.5, to_deg: -50, speed_deg_s: 25, profile: cosine}
  - {type: move, link: B, start: 4.5, to_deg: 30, speed_deg_s: 20, profile: cosine, capture: true}

captures:
  times: [0.0]

outputs:
  state_every: 10
