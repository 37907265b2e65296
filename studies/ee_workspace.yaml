# End-effector tracking across the workspace (issue 27): 0.15 m lines in 8 directions from 6
# start poses (the issue's three first), each planned at load and tracked by the resolved-rate
# loop with its null-space task, base free, motion capture with 0.5 mm / 0.05 deg noise. A line
# the feasibility check refuses fails its case at load with the reason (the map leaves it
# blank; the table names the reason). Figure: docs/ee_workspace_map.png.
#
#   build/fssim sweep studies/ee_workspace.yaml
name: ee_workspace
scenario: ../scenarios/ee_tracking.yaml
seed: 27
combination: product

parameters:
  - name: direction_deg
    path: scenario.control.end_effector.line.direction_deg
    values: [-90, -45, 0, 30, 60, 90, 135, 180]
  - zip:
      - {name: pose, path: scenario.description, values: [p0, p1, p2, p3, p4, p5]}
      - {name: A_deg, path: scenario.initial.q_deg.A, values: [20, -15, 0, 40, -40, 10]}
      - {name: B_deg, path: scenario.initial.q_deg.B, values: [40, 45, 30, 60, 30, 70]}
      - {name: C_deg, path: scenario.initial.q_deg.C, values: [50, 30, 30, -30, 60, 20]}
      - {name: D_deg, path: scenario.initial.q_deg.D, values: [30, 40, 30, 45, 60, -50]}
  - name: length
    path: scenario.control.end_effector.line.length
    values: [0.15]
  - name: duration
    path: scenario.control.end_effector.line.duration
    values: [12]
  - name: start
    path: scenario.control.end_effector.line.start
    values: [0.5]
  - name: settle
    path: scenario.control.end_effector.settle
    values: [0.5]

metrics:
  - {name: err_true_m, summary: control.end_effector.error_true_max_m}
  - {name: err_mocap_m, summary: control.end_effector.error_mocap_max_m}
  - {name: base_yaw_rad, summary: control.end_effector.base_rotation_max_rad}
  - {name: sigma_min, summary: control.end_effector.sigma_min}

figures:
  - name: ee_workspace_map
    type: map
    title: "max true end-effector error [m] over line direction x start pose (0.15 m in 12 s)"
    x: direction_deg
    y: A_deg
    z: err_true_m
    x_label: line direction [deg]
    y_label: start pose (by joint A) [deg]
