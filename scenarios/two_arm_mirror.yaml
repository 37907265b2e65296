# Two 4-link arms on opposite faces (+x: A-D, -x: E-H) moving mirror-symmetrically about the
# plane x = 0: every joint of the -x arm turns by the negative of its +x twin (the -x face frame
# is the +x one turned 180 deg about z, so a mirror image has negated joint angles). The
# reactions cancel in x and in yaw: the base may only move along y. Ideal servo, so that both
# arms follow their commands exactly and the symmetry is not broken by encoder rounding.
name: two_arm_mirror
description: two arms on +x and -x moving as mirror images; base yaw and x stay zero
testbed: models/fss_marsman_two_arm.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 12
seed: 1
devices:
  servo: ideal

commands:   # each pair of twins gets the same profile with opposite signs
  - {type: move, link: A, start: 0.5, duration: 4, to_deg: 40, profile: cosine}
  - {type: move, link: E, start: 0.5, duration: 4, to_deg: -40, profile: cosine}
  - {type: move, link: B, start: 1.5, duration: 4, to_deg: -60, profile: cosine}
  - {type: move, link: F, start: 1.5, duration: 4, to_deg: 60, profile: cosine}
  - {type: move, link: C, start: 2.0, duration: 3, to_deg: 45, profile: trapezoid, accel_deg_s2: 40}
  - {type: move, link: G, start: 2.0, duration: 3, to_deg: -45, profile: trapezoid, accel_deg_s2: 40}
  - {type: move, link: D, start: 6.0, duration: 3, to_deg: 60, profile: cosine}
  - {type: move, link: H, start: 6.0, duration: 3, to_deg: -60, profile: cosine}
  - {type: move, link: A, start: 9.0, duration: 2, to_deg: 0, profile: cosine}
  - {type: move, link: E, start: 9.0, duration: 2, to_deg: 0, profile: cosine}

captures:
  times: [0.0, 12.0]

outputs:
  state_every: 10
