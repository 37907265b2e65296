# A Monte Carlo over table tilt: 50 tilts of random size (log-uniform, 1 to 100 urad) and
# direction (uniform), zipped value by value, each case with its own device seed. Measures the
# base drift the tilt adds to joint B's maneuvers and what the analytic models miss: the plain
# analytic model (told nothing about the tilt), the thesis's frozen-attitude shortcut, and the
# model told about the tilt ("informed", docs/COMPARE.md).
#
#   build/fssim sweep studies/tilt_monte_carlo.yaml
name: tilt_monte_carlo
scenario: ../scenarios/joint_B.yaml
seed: 7
case_seed: per_case
combination: zip

parameters:
  - name: tilt_urad
    path: scenario.devices.table_tilt.angle_urad
    random: {distribution: log_uniform, low: 1, high: 100, count: 50}
  - name: direction_deg
    path: scenario.devices.table_tilt.direction_deg
    random: {distribution: uniform, low: 0, high: 360, count: 50}

metrics:
  - {name: drift_x, summary: base.drift.x}
  - {name: drift_y, summary: base.drift.y}
  - {name: analytic_err, compare: predictions.analytic.max_pos}   # [m]
  - {name: frozen_err, compare: predictions.frozen.max_pos}
  - {name: informed_err, compare: predictions.informed.max_pos}
  - {name: missed_share, compare: predictions.analytic.missed_pos_share}

figures:
  - name: missed
    type: points
    title: "position error of the analytic models over the run, against the tilt"
    x: tilt_urad
    y: [analytic_err, frozen_err, informed_err]
    log: [x, y]
    x_label: table tilt [urad]
    y_label: max |position error| [m]
