# The default scenario (`fssim run`): the nominal FSS with its 4-link MARSMAN arm on ideal air
# bearings, each joint moved in turn through the full device emulation (ground station at 10 Hz,
# firmware, Copley velocity loop, torque sensors, telemetry). The joints go out to +30 deg one
# after the other and come back in the same order: a closed loop in joint space that leaves the
# base turned and displaced (the system is non-holonomic), while total momentum stays zero and
# the system CoM stays where it was.
name: default
description: each joint moved out and back in turn; a joint-space loop that leaves the base turned
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 20
seed: 1

commands:   # cosine profiles: 30 deg in 2 s (peak 30 deg/s), 0.25 s between moves
  - {type: move, link: A, start: 0.5, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: B, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: C, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine}
  - {type: move, link: D, delay: 0.25, to_deg: 30, speed_deg_s: 30, profile: cosine, capture: true}
  - {type: move, link: A, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: B, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: C, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine}
  - {type: move, link: D, delay: 0.25, to_deg: 0, speed_deg_s: 30, profile: cosine, capture: true}

captures:
  times: [0.0]

outputs:
  state_every: 10       # 100 Hz rows

render:     # the largest excursion, the maneuver's end and the run's end, oblique and from
            # above (the base's and the end effector's trails); a contact sheet of the run
  - {kind: still, name: oblique, times: auto, camera: oblique, width: 640, height: 480}
  - {kind: still, name: top, times: auto, camera: top, width: 640, height: 480}
  - {kind: sheet, name: sheet, camera: oblique, frames: 8, columns: 4, width: 1280, height: 480}
