# The sweep of scripts/bench-sweep.sh: 40 cases of about 1 s each on this project's machine
# (the contact bearing scenario, 20 s simulated; each case its own seed and base mass).
name: bench_sweep
scenario: ../scenarios/bearing_contact.yaml
case_seed: per_case
parameters:
  - {name: duration, path: scenario.duration, values: [20]}
  - {name: base_mass, path: testbed.base.mass, grid: {from: 11, to: 13, count: 40}}
metrics:
  - {name: drift_yaw, summary: base.drift.yaw}
  - {name: com_drift, summary: com_drift}
