# FSS with a branching MARSMAN arm: link B carries two children (C, continuing the chain to D,
# and E, a side branch placed 45 degrees off B's axis), plus a short 2-link arm on the +y face.
name: fss_marsman_branching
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
    inertia: [0.04, 0.04, 0.04]     # about the CoM [kg m^2]
    length: 0.39                    # DH a, joint to joint [m]
    com: [0.195, 0.0, 0.0]          # CoM in the link frame (b = a/2) [m]
    joint:
      type: revolute
      axis: [0, 0, 1]
      lower_deg: -90                # mechanical travel; the firmware stops at 85 deg
      upper_deg: 90
    # armature (rotor inertia at the output) defaults to gear_ratio^2 x motor_inertia of the
    # servo settings: 30^2 x 2.9e-6 = 2.61e-3 kg m^2 for the FHA-8C-30 (docs/DEVICES.md).
    servo: {gear_ratio: 30, motor_inertia: 29000}
    torque_limit: 13.0              # peak output torque [N m]
    pad: {position: [0.195, 0.0, -0.12], radius: 0.03}
    rgba: [0.16, 0.38, 0.75, 1.0]

arms:
  - name: arm
    face: +x
    base_to_joint1: {x: 0.2, y: 0.0, z: -0.13, theta_deg: 0.0}
    links:
      - {name: A, type: marsman}
      - {name: B, type: marsman, rgba: [0.90, 0.55, 0.15, 1.0]}
      - {name: C, type: marsman}
      - {name: D, type: marsman, rgba: [0.90, 0.55, 0.15, 1.0]}
      - name: E
        type: marsman
        parent: B                     # a branch starting mid-arm
        attach: {xyz: [0.39, 0.0, 0.0], rpy_deg: [0, 0, 45]}
        length: 0.30
        mass: 2.2
        com: [0.15, 0.0, 0.0]
        pad: {position: [0.15, 0.0, -0.12]}
        rgba: [0.20, 0.65, 0.35, 1.0]
  - name: side
    face: +y
    links:
      - {name: S1, type: marsman, rgba: [0.55, 0.35, 0.75, 1.0]}
      - {name: S2, type: marsman, rgba: [0.85, 0.30, 0.30, 1.0]}
