"""MuJoCo warnings are counted per run (docs/SIMULATION.md, "MuJoCo warnings per run"): two runs in
two threads at once (the GIL is released while a run steps), one of which makes MuJoCo warn,
each report only their own warnings. A process-wide count taken before and after each run gave
the quiet run the other run's warning."""

import threading

import fssim
from conftest import SOURCE_DIR, scenario

# A 1e8-kg link makes the contact model blow up within a few steps: MuJoCo warns (bad QPOS/QACC)
# and the run stops as diverged (tests/cli/cli_hardening_test.cpp uses the same scenario).
HEAVY = """testbed:
  file: {models}/fss_marsman_nominal.yaml
  overrides: {{link_types: {{marsman: {{mass: 1e8}}}}}}
duration: 2
bearing: contact
commands:
  - {{type: step, link: B, start: 0, end: 1.5, velocity_deg_s: 80}}
"""


def test_two_threads_each_report_their_own_warnings(tmp_path):
    heavy = tmp_path / "heavy.yaml"
    heavy.write_text(HEAVY.format(models=SOURCE_DIR / "models"))
    results = {}
    quiet_started = threading.Event()

    def quiet():
        quiet_started.set()
        results["quiet"] = fssim.run(scenario("default.yaml"), max_duration=4.0)

    def warns():
        quiet_started.wait()
        results["heavy"] = fssim.run(str(heavy))

    threads = [threading.Thread(target=quiet), threading.Thread(target=warns)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    h, q = results["heavy"].summary, results["quiet"].summary
    assert not results["heavy"].complete
    assert h["mujoco_warnings"]["count"] >= 1
    assert "Nan, Inf or huge" in h["mujoco_warnings"]["first"]
    assert results["quiet"].complete
    assert q["mujoco_warnings"] == {"count": 0, "first": None}
    assert not q["flagged"]
