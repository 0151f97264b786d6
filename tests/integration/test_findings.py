#!/usr/bin/python3
"""Tests of scripts/findings.py (`make findings`), run by ctest.

  test_findings.py smoke STAIRLAB WORKDIR   the driver on a tiny configuration (--smoke --only noise:
                                            two one-step climbs) writes noise.md and summary.md
                                            with every header field and a table, from the database
  test_findings.py units                    the pieces with an independent answer: the exact
                                            binomial interval's closed-form ends, the README block
                                            check, the value lists of the headers, and trace
                                            measures equal on a trace of either format
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, os.path.join(ROOT, "runner", "plot"))

HEADER_FIELDS = ["plant: ", "engine: ", "physics rate: ", "control period: ", "noise seeds", "runs: "]


def fail(text):
    print("FAIL: " + text)
    sys.exit(1)


def check(cond, text):
    if not cond:
        fail(text)


def smoke(stairlab, work):
    shutil.rmtree(work, ignore_errors=True)
    results, out = os.path.join(work, "results"), os.path.join(work, "docs")
    argv = [sys.executable, os.path.join(ROOT, "scripts", "findings.py"), "--smoke", "--only", "noise", "--jobs", "2",
            "--stairlab", stairlab, "--results", results, "--out", out, "--no-readme"]
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=300)
    print(p.stdout + p.stderr)
    check(p.returncode == 0, f"findings.py exited {p.returncode}")
    check(re.search(r"noise +\d+\.\d s", p.stdout) and re.search(r"total +\d+\.\d s", p.stdout),
          "no per-section and total wall time printed")
    with open(os.path.join(out, "noise.md"), encoding="utf-8") as f:
        noise = f.read()
    for field in HEADER_FIELDS:
        check(field in noise, f"noise.md: header field '{field}' missing")
    check("stairlab sweep experiments/paper-airbus-staircase.yaml" in noise, "noise.md: the command is not stated")
    check("- engine: bullet" in noise and "- physics rate: 1000 Hz" in noise and "- control period: 0.005 s" in noise,
          "noise.md: engine, rate or period not read from the stored configs")
    check("(`simulation.noise_seed`): 0, 1;" in noise, "noise.md: the noise seeds 0, 1 are not listed")
    check(re.search(r"^\| falls \| 0 / 2 \(95 % Clopper–Pearson interval 0\.0–84\.2 %\) \|$", noise, re.M) or
          re.search(r"^\| falls \| [12] / 2 ", noise, re.M), "noise.md: no falls row with its interval")
    check(re.search(r"^\|---\|---\|$", noise, re.M), "noise.md: no table")
    with open(os.path.join(out, "summary.md"), encoding="utf-8") as f:
        summary = f.read()
    check(re.search(r"^\| noise \| .* \| `noise.md` \| – \| \*\*\w+\*\*: \d/2 seeds", summary, re.M),
          "summary.md: no noise row with a verdict for the realistic plant")
    for name in ("phenomena.md", "engines.md"):
        check(not os.path.exists(os.path.join(out, name)), f"{name} written without a database")
    # Idempotent: a second run resumes (nothing to run) and writes the same documents.
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=300)
    check(p.returncode == 0, "second run failed")
    with open(os.path.join(out, "noise.md"), encoding="utf-8") as f:
        check(f.read() == noise, "noise.md differs after a second run on the same database")
    print("findings smoke: OK")


def units():
    import findings
    import findings_common as fc
    # Clopper-Pearson: for 0 of n the upper end is 1 - (alpha/2)^(1/n); for n of n the lower end (alpha/2)^(1/n).
    for n in (2, 10, 50):
        lo, hi = fc.clopper_pearson(0, n)
        check(lo == 0.0 and abs(hi - (1 - 0.025 ** (1 / n))) < 1e-9, f"clopper_pearson(0, {n}) = {lo}, {hi}")
        lo, hi = fc.clopper_pearson(n, n)
        check(hi == 1.0 and abs(lo - 0.025 ** (1 / n)) < 1e-9, f"clopper_pearson({n}, {n}) = {lo}, {hi}")
    lo, hi = fc.clopper_pearson(5, 10)
    check(abs(lo + hi - 1.0) < 1e-9 and lo < 0.5 < hi, "clopper_pearson(5, 10) is not symmetric about 0.5")
    check(fc.value_list([0, 1, 2, 3]) == "0–3" and fc.value_list([0, 1]) == "0, 1"
          and fc.value_list([3, 2433363436]) == "3, 2433363436", "value_list")
    with tempfile.TemporaryDirectory() as d:
        summary, readme = os.path.join(d, "summary.md"), os.path.join(d, "README.md")
        with open(summary, "w", encoding="utf-8") as f:
            f.write("| a |\n|---|\n")
        with open(readme, "w", encoding="utf-8") as f:
            f.write(f"# x\n\n{findings.BEGIN}\n| a |\n|---|\n{findings.END}\n\nrest\n")
        check(findings.check_readme(readme, summary) == 0, "check_readme: equal block refused")
        with open(summary, "w", encoding="utf-8") as f:
            f.write("| b |\n|---|\n")
        check(findings.check_readme(readme, summary) == 1, "check_readme: a different block accepted")
        check(findings.update_readme(readme, "| b |\n|---|\n") and findings.check_readme(readme, summary) == 0,
              "update_readme did not write the block")
        with open(readme, encoding="utf-8") as f:
            check(f.read().endswith(f"{findings.END}\n\nrest\n"), "update_readme changed the text around the block")
    trace_formats()
    print("findings units: OK")


def trace_formats():
    """A small trace written in format 1 (no format line, dcm_x ...) and in format 2 (the format
    line, dcm_x_m ...): phenomena_trace.load gives the same columns under the current names, so
    the measures findings*.py take from traces are equal."""
    import math
    import phenomena_trace as pt
    import trace_format as tf
    names = ["time_s", "phase", "step", "dcm_ref_x", "dcm_ref_y", "dcm_x", "dcm_y", "zmp_valid"]
    rows = []
    for i in range(400):
        t = 0.005 * i
        phase = "initial_double_support" if t < 0.2 else "single_support"
        ref = 0.1 * t
        rows.append([f"{t:.3f}", phase, "0" if t < 0.2 else "1", f"{ref:.6f}", "0.000000",
                     f"{ref + 0.002 * math.sin(40 * t):.6f}", f"{0.001 * math.cos(30 * t):.6f}", "1"])
    with tempfile.TemporaryDirectory() as d:
        old, new = os.path.join(d, "old.csv"), os.path.join(d, "new.csv")
        with open(old, "w") as f:
            f.write(",".join(names) + "\n" + "".join(",".join(r) + "\n" for r in rows))
        with open(new, "w") as f:
            f.write(tf.FORMAT_LINE + "\n" + ",".join(tf.current_name(n, 1) for n in names) + "\n"
                    + "".join(",".join(r) + "\n" for r in rows))
        a, b = pt.load(old), pt.load(new)
        check(a == b, "phenomena_trace.load: a format-1 trace reads unlike its format-2 copy")
        check("dcm_x_m" in a and "dcm_x" not in a, f"phenomena_trace.load: columns {sorted(a)}")
        check(pt.osc_measures(a) == pt.osc_measures(b), "osc measures differ between the trace formats")
        with open(os.path.join(d, "future.csv"), "w") as f:
            f.write("# stairlab trace format 3\ntime_s,phase\n")
        try:
            pt.load(os.path.join(d, "future.csv"))
            fail("phenomena_trace.load read a trace of format 3")
        except tf.TraceFormatError as e:
            check("expected trace format 1 to 2" in str(e), f"format 3: {e}")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "smoke":
        smoke(os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]))
    elif len(sys.argv) == 2 and sys.argv[1] == "units":
        units()
    else:
        print(__doc__)
        sys.exit(2)
