# NPS Floating Spacecraft Simulator with one 4-link MARSMAN arm: the thesis's calibrated values
# (Drew 2016, Chapter V.F, Figures 64 and 65). Kinematic calibration: DH a, joint offsets and the
# base-to-joint-1 transform; dynamic calibration: link Izz and b (CoM to distal joint).
name: fss_marsman_calibrated
bearing: ideal            # ideal | contact | free
gravity: 9.80665          # [m/s^2]
table_size: [4.0, 4.0]    # granite monolith [m]
timestep: 0.001           # [s]

base:
  mass: 12.0                        # [kg]
  inertia: [0.22, 0.22, 0.22]       # principal moments about the CoM [kg m^2]
  footprint: [0.32, 0.32, 0.40]     # box x, y, z [m]
  com_height: 0.25                  # CoM above the table [m]
  faces:                            # joint-1 mount per face, in the face frame (the +x arm
                                    # gives its own: base_to_joint1)
    -x: {mount: [0.2, 0.0, -0.13]}  # x out of the face, y, z relative to the base CoM [m]
    +y: {mount: [0.2, 0.0, -0.13]}
    -y: {mount: [0.2, 0.0, -0.13]}
  pads:                             # air pads under the base, in the base frame [m]
    - {position: [0.10, 0.0, -0.25], radius: 0.035}
    - {position: [-0.05, 0.0866, -0.25], radius: 0.035}
    - {position: [-0.05, -0.0866, -0.25], radius: 0.035}
  marker: [0.0, 0.0, 0.20]          # VICON marker site [m]
  rgba: [0.78, 0.78, 0.80, 1.0]

link_types:
  marsman:
    mass: 2.88                      # [kg]
    inertia: [0.04, 0.04, 0.034634] # about the CoM; Izz calibrated [kg m^2]
    length: 0.382532                # DH a, calibrated (links 1-3) [m]
    com: [0.191266, 0.0, 0.0]       # CoM in the link frame: a - b, b = 0.191266 [m]
    joint:
      type: revolute
      axis: [0, 0, 1]
      lower_deg: -90                # mechanical travel; the firmware stops at 85 deg
      upper_deg: 90
    # armature (rotor inertia at the output) defaults to gear_ratio^2 x motor_inertia of the
    # servo settings: 30^2 x 2.9e-6 = 2.61e-3 kg m^2 for the FHA-8C-30 (docs/DEVICES.md).
    servo: {gear_ratio: 30, motor_inertia: 29000}
    torque_limit: 13.0              # peak output torque [N m]
    pad: {position: [0.191266, 0.0, -0.12], radius: 0.03}
    rgba: [0.16, 0.38, 0.75, 1.0]

arms:
  - name: arm
    face: +x
    base_to_joint1: {x: 0.205857, y: 0.015531, z: -0.13, theta_deg: 18.211043}
    links:
      - {name: A, type: marsman}      # joint 1's offset is folded into base_to_joint1.theta
      - {name: B, type: marsman, offset_deg: 5.801469, rgba: [0.90, 0.55, 0.15, 1.0]}
      - {name: C, type: marsman, offset_deg: -3.402930}
      - name: D
        type: marsman
        offset_deg: -1.391795
        length: 0.335136            # the last link is shorter
        com: [0.167568, 0.0, 0.0]   # a - b, b = 0.167568
        pad: {position: [0.167568, 0.0, -0.12]}
        rgba: [0.90, 0.55, 0.15, 1.0]
