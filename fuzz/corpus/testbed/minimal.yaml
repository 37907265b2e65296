name: m
base: {mass: 1, inertia: [1, 1, 1], footprint: [0.3, 0.3, 0.3], com_height: 0.2}
arms:
  - name: a
    face: +y
    base_to_joint1: {x: 0.2, z: -0.1, theta_deg: 10}
    links:
      - {name: L1, mass: 1, inertia: [0.01, 0.01, 0.01], length: 0.3, joint: {type: prismatic, lower: -0.1, upper: 0.2}, armature: 0.1}
      - {name: L2, mass: 1, inertia: [0.01, 0.01, 0.01], length: 0.3, servo: {gear_ratio: 50}, pad: {radius: 0.02}}
      - {name: L3, parent: L1, mass: 1, inertia: [0.01, 0.01, 0.01, 0, 0, 0], length: 0.1, attach: {xyz: [0.3, 0, 0], rpy_deg: [0, 0, 30]}, joint: {axis: [0, 1, 1], lower_deg: -10, upper_deg: 20}}
