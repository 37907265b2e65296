# A drifting target captured on ideal bearings: the servicer holds its three-link arm straight
# out (every servo at rest), the target (6 kg) drifts toward it at 1 cm/s with its handle facing
# the probe on link C's tip; the latch is automatic, at the first step the probe is inside the
# capture envelope (2 cm, 15 deg, 5 cm/s), and the weld holds the pair from then on. The
# summary's `capture` object gives the latch time, the relative speed and impulse at the latch,
# the peak joint torques and the base's disturbance (docs/SCENARIOS.md, "capture").
name: capture_drifting
testbed:
  file: models/fss_marsman_nominal.yaml
  overrides:
    arms:
      - name: arm
        face: +x
        base_to_joint1: {x: 0.2, y: 0.0, z: -0.13, theta_deg: 0.0}
        links:
          - {name: A, type: marsman}
          - {name: B, type: marsman, rgba: [0.90, 0.55, 0.15, 1.0]}
          - {name: C, type: marsman, tool: {kind: probe}}
    vehicles:
      - name: target
        mass: 6.0
        inertia: [0.09, 0.09, 0.09]
        footprint: [0.30, 0.30, 0.30]
        com_height: 0.15
        rgba: [0.55, 0.62, 0.70, 1.0]
        fixture: {kind: handle, mount: [-0.15, 0.0, -0.03], yaw_deg: 180, standoff: 0.05}
        pose: {x: 1.66, y: 0.002, yaw_deg: 0}
        twist: {vx: -0.01, vy: 0.0, yaw_rate_deg_s: 0}
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 6
seed: 1
capture: {vehicle: target}
outputs:
  state_every: 10       # 100 Hz rows
