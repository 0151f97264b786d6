#!/usr/bin/python3
"""The report's "Beyond the paper" section on a small real database, run by ctest:

  test_report_beyond.py STAIRLAB WORKDIR

A sweep of the paper's experiment on a two-tread staircase (rises 0.10 and 0.14 m, both stair modes,
both patterns, noise seed 0: 8 short runs) and a push-limit of one direction (2 runs) into one
database, then `stairlab report`. The section's figures are checked against the database read
directly (sqlite3): the highest rise per stair mode and pattern, each mode's and pattern's metrics
(one run per cell: the mean is the run's value), the stair modes' single supports, the push limit.
A second database with neither a second rise, mode nor pattern, nor a push limit, gets no section.
"""

import json
import os
import shutil
import sqlite3
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXPERIMENT = "experiments/paper-airbus-staircase.yaml"
SHORT = ["scene.num_steps=2", "simulation.plant.push_tread=1"]
RISES = [0.1, 0.14]
MODES = ["both_feet_per_tread", "one_foot_per_tread"]
PATTERNS = ["lipm_mpc", "dcm_vrp"]


def fail(text):
    print("FAIL: " + text)
    sys.exit(1)


def check(cond, text):
    if not cond:
        fail(text)


def run(argv):
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        fail(f"{' '.join(argv)} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    return p.stdout


def runs_of(db):
    """{(rise, mode, pattern): (climbed, metrics, config)} of the unpushed runs, read directly."""
    con = sqlite3.connect(db)
    out = {}
    for run_id, config_json in con.execute("SELECT id, config_json FROM runs WHERE status = 'done'"):
        config = json.loads(config_json)
        if config["simulation.plant.push_impulse_ns"] != 0:
            continue
        metrics = {k: v if v is not None else t for k, v, t in
                   con.execute("SELECT name, value_real, value_text FROM metrics WHERE run_id = ?", (run_id,))}
        climbed = metrics["fell"] < 0.5 and metrics["steps_completed"] >= metrics["steps_planned"]
        key = (round(config["scene.step_height_m"], 6), config["gait.stair_mode"], config["gait.pattern"])
        check(key not in out, f"two unpushed runs of {key}")
        out[key] = (climbed, metrics, config)
    return out


def main(stairlab, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    db = os.path.join(work, "beyond.db")
    run([stairlab, "sweep", EXPERIMENT] + SHORT + ["scene.step_height_m=" + ",".join(str(h) for h in RISES),
                                                   "gait.stair_mode=" + ",".join(MODES),
                                                   "gait.pattern=" + ",".join(PATTERNS), "simulation.noise_seed=0",
                                                   "--db", db, "--jobs", "2"])
    # At the first rise, so its unpushed run is the sweep's (read back, not run again).
    run([stairlab, "push-limit", EXPERIMENT] + SHORT + [f"scene.step_height_m={RISES[0]}", "--db", db, "--directions", "forward", "--seeds", "0",
                                                        "--max-impulse", "4", "--tolerance", "4", "--jobs", "2"])
    out = os.path.join(work, "report")
    run([stairlab, "report", db, "--out", out])
    with open(os.path.join(out, "report.md"), encoding="utf-8") as f:
        md = f.read()
    with open(os.path.join(out, "report.json"), encoding="utf-8") as f:
        beyond = json.load(f).get("beyond")
    check(beyond is not None and "## Beyond the paper" in md, "no Beyond the paper section")
    for heading in ("### The highest rise climbed, per gain set and gait", "### One foot per tread against both feet",
                    "### Push robustness", "### The pattern generators"):
        check(heading in md, f"report.md: no '{heading}'")
    truth = runs_of(db)
    check(len(truth) == len(RISES) * len(MODES) * len(PATTERNS), f"{len(truth)} unpushed runs in the database")

    # (a) one group per stair mode and pattern (the paper's gains; the plan is the paper's at these rises),
    # its highest rise the last of the ascending rises up to which every run climbed.
    groups = beyond["highest_rise"]
    check(sorted((g["stair_mode"], g["pattern"]) for g in groups) == sorted((m, p) for m in MODES for p in PATTERNS),
          f"highest-rise groups: {[(g['stair_mode'], g['pattern'], g['apex']) for g in groups]}")
    for g in groups:
        check(g["gains"] == "the paper's" and g["plan"] == "the paper's", f"group {g['stair_mode']}: {g['gains']}, {g['plan']}")
        check(g["rises_m"] == RISES, f"{g['stair_mode']} {g['pattern']}: rises {g['rises_m']}")
        expected = None
        for h in RISES:
            if not truth[(h, g["stair_mode"], g["pattern"])][0]:
                break
            expected = h
        check(g["highest_climbed_m"] == expected, f"{g['stair_mode']} {g['pattern']}: highest {g['highest_climbed_m']}, "
                                                  f"the database says {expected}")
        falls = sum(1 for h in RISES if truth[(h, g["stair_mode"], g["pattern"])][1]["fell"] >= 0.5)
        check(g["falls"] == falls, f"{g['stair_mode']} {g['pattern']}: {g['falls']} falls, the database {falls}")
    # One foot per tread: the apex over two rises, raised above the paper's; both feet: the paper's.
    apex = {g["stair_mode"]: g["apex"] for g in groups}
    check(apex["one_foot_per_tread"] == "raised" and apex["both_feet_per_tread"].startswith("the paper's"),
          f"apex labels {apex}")

    # (b) at each rise and pattern, one row per stair mode, its figures the run's.
    modes = beyond["stair_modes"]
    check(len(modes) == len(RISES) * len(PATTERNS) * len(MODES), f"{len(modes)} stair-mode rows")
    for m in modes:
        rise, _, pattern, _ = m["context"]
        climbed, metrics, config = truth[(rise, m["value"], pattern)]
        check(m["runs"] == 1 and m["climbed"] == int(climbed), f"stair-mode row {m['context']} {m['value']}")
        check(m["single_support_s"] == [config["gait.single_support_s"]], f"single support {m['single_support_s']}")
        for name in ("dcm_error_rms_m", "zmp_error_rms_m", "max_knee_torque_nm"):
            check(m["metrics"][name]["mean"] == metrics[name], f"{m['value']} {pattern} {rise}: {name}")
    ss = {m["value"]: m["single_support_s"][0] for m in modes}
    check(ss["one_foot_per_tread"] > ss["both_feet_per_tread"], f"single supports {ss}")

    # (c) the push limit, as stored.
    con = sqlite3.connect(db)
    survived = con.execute("SELECT survived_ns FROM push_limits WHERE direction = 'forward'").fetchone()[0]
    push = beyond["push"]
    check(len(push) == 1 and push[0]["directions"]["forward"]["smallest_ns"] == survived,
          f"push summary {push}, stored {survived}")
    check("### Push robustness" in md and "\"Push limits\" section" in md and "## Push limits" in md,
          "the push part does not point to the Push limits section")

    # (d) at each rise and stair mode, one row per pattern, its figures the run's.
    patterns = beyond["patterns"]
    check(len(patterns) == len(RISES) * len(MODES) * len(PATTERNS), f"{len(patterns)} pattern rows")
    for m in patterns:
        rise, _, mode = m["context"][:3]
        _, metrics, _ = truth[(rise, mode, m["value"])]
        check(m["metrics"]["max_knee_torque_nm"]["mean"] == metrics["max_knee_torque_nm"]
              and m["metrics"]["dcm_error_rms_m"]["mean"] == metrics["dcm_error_rms_m"], f"pattern row {m}")
    check("Highest rise climbed every step on every seed, per pattern:" in md, "no highest rise per pattern")

    # Nothing beyond the paper in a kp sweep at one rise, one mode, one pattern, without pushes.
    plain = os.path.join(work, "plain.db")
    run([stairlab, "sweep", EXPERIMENT] + SHORT + ["scene.step_height_m=0.1", "stabilizer.dcm.kp=5,6",
                                                   "--db", plain, "--jobs", "2"])
    run([stairlab, "report", plain, "--out", os.path.join(work, "plain")])
    with open(os.path.join(work, "plain", "report.md"), encoding="utf-8") as f:
        check("Beyond the paper" not in f.read(), "a Beyond the paper section without its data")
    print("report beyond: OK")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    main(os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]))
