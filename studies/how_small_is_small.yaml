# "How small is small?" (Drew 2016, Chapter VI.B.1): at what base/manipulator mass and inertia
# ratios does the arm's motion stop mattering to the base? Base mass, base inertia and link mass
# are swept; each case moves the four joints in turn (how_small_is_small_scenario.yaml) and
# measures the base's rotation and displacement per joint maneuver and the end-effector error
# of a fixed-base model. Results and reading: docs/HOW_SMALL_IS_SMALL.md.
#
#   build/fssim sweep studies/how_small_is_small.yaml -o out/sweeps/how_small_is_small
#
# Ratios at the nominal link mass (4 x 2.88 kg; I_m,zz = 13.414 kg m^2 about the base CoM,
# arm straight): mass ratio 0.5 .. 500, inertia ratio 0.05 .. 500 (the nominal FSS: 1.04 and
# 0.016). Half and twice the link mass shift both ratios by a factor of 2.
name: how_small_is_small
scenario: how_small_is_small_scenario.yaml

parameters:
  - name: base_mass            # [kg]: mass ratio 0.5 .. 500 at the nominal link mass
    path: testbed.base.mass
    grid: {from: 5.76, to: 5760, count: 10, scale: log}
  - name: base_izz             # [kg m^2], all three principal moments: inertia ratio 0.05 .. 500
    path: ["testbed.base.inertia[0]", "testbed.base.inertia[1]", "testbed.base.inertia[2]"]
    grid: {from: 0.6707, to: 6707, count: 13, scale: log}
  - name: link_mass            # [kg] per link (link inertia kept at 0.04 kg m^2)
    path: testbed.link_types.marsman.mass
    values: [1.44, 2.88, 5.76]

metrics:
  - {name: mass_ratio, derived: mass_ratio}
  - {name: inertia_ratio, derived: inertia_ratio}
  - {name: error, derived: fixed_base_error}        # the worst of the four maneuvers
  - {name: error_A, derived: fixed_base_error, maneuver: 0}
  - {name: error_B, derived: fixed_base_error, maneuver: 1}
  - {name: error_C, derived: fixed_base_error, maneuver: 2}
  - {name: error_D, derived: fixed_base_error, maneuver: 3}
  - {name: rot_A, derived: base_rotation, maneuver: 0}      # [rad]
  - {name: rot_B, derived: base_rotation, maneuver: 1}
  - {name: rot_C, derived: base_rotation, maneuver: 2}
  - {name: rot_D, derived: base_rotation, maneuver: 3}
  - {name: shift_A, derived: base_shift, maneuver: 0}       # [m]
  - {name: shift_B, derived: base_shift, maneuver: 1}
  - {name: shift_C, derived: base_shift, maneuver: 2}
  - {name: shift_D, derived: base_shift, maneuver: 3}
  - {name: travel_A, derived: ee_travel, maneuver: 0}       # [m]
  - {name: analytic_err, compare: predictions.analytic.max_pos}  # [m] model vs MuJoCo

thresholds:
  - {name: inertia_needed, metric: error, along: base_izz, report: inertia_ratio,
     levels: [0.1, 0.01]}
  - {name: mass_needed, metric: error, along: base_mass, report: mass_ratio,
     levels: [0.1, 0.01]}

figures:
  - name: error_map
    type: map
    title: "fixed-base end-effector error (worst joint maneuver), nominal links"
    x: mass_ratio
    y: inertia_ratio
    z: error
    where: {link_mass: 2.88}
    log: [x, y, z]
    x_label: base / manipulator mass ratio
    y_label: base / manipulator inertia ratio
    size: [640, 480]
  - name: error_vs_inertia
    title: "fixed-base error against the inertia ratio, per mass ratio (nominal links)"
    x: inertia_ratio
    y: error
    series: mass_ratio
    where: {link_mass: 2.88}
    log: [x, y]
    levels: [0.1, 0.01]
    x_label: base / manipulator inertia ratio
    y_label: "|end-effector error| / end-effector travel"
    size: [720, 420]
  - name: error_vs_mass
    title: "fixed-base error against the mass ratio, per inertia ratio (nominal links)"
    x: mass_ratio
    y: error
    series: inertia_ratio
    where: {link_mass: 2.88}
    log: [x, y]
    levels: [0.1, 0.01]
    x_label: base / manipulator mass ratio
    y_label: "|end-effector error| / end-effector travel"
    size: [720, 420]
  - name: rotation_per_joint
    title: "base rotation per joint maneuver (30 deg), mass ratio 5"
    x: inertia_ratio
    y: [rot_A, rot_B, rot_C, rot_D]
    where: {link_mass: 2.88, base_mass: 57.6}
    log: [x, y]
    x_label: base / manipulator inertia ratio
    y_label: "|base rotation| [rad]"
  - name: shift_per_joint
    title: "base displacement per joint maneuver (30 deg), inertia ratio 5"
    x: mass_ratio
    y: [shift_A, shift_B, shift_C, shift_D]
    where: {link_mass: 2.88, base_izz: 67.07}
    log: [x, y]
    x_label: base / manipulator mass ratio
    y_label: "|base displacement| [m]"
  - name: link_mass_check
    type: points
    title: "error against the inertia ratio for three link masses, heaviest base"
    x: inertia_ratio
    y: error
    series: link_mass
    where: {base_mass: 5760}
    log: [x, y]
    x_label: base / manipulator inertia ratio
    y_label: "|end-effector error| / end-effector travel"
