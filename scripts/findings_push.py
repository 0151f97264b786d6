"""docs/findings/push.md (issue 22 §3): the largest push survived at mid single support on the third
tread (the simulation.plant.push_* defaults), forward, backward, left and right, noise seeds 0-2, for
the paper's tuning (`stairlab push-limit`) and for the best point of a small `stairlab tune` of the
push objective (experiments/tune-push-limit.yaml, noise seed 0); then `stairlab push-limit` of that
point on the same seeds. Bullet, realistic plant, the scene's physics rate. Everything goes into the
database beyond.md and pattern.md fill (findings_common.beyond_db), and the section ends with
`stairlab report` on it: its "Beyond the paper" section covers all three."""

import json
import os

import findings_common as fc
from findings_common import Document
from report_data import connect_read_only

CLIMB_FILE = "experiments/paper-airbus-staircase.yaml"
TUNE_FILE = "experiments/tune-push-limit.yaml"
TUNE_EXPERIMENT = "tune-push-limit"  # its name:
PLANT = "realistic"
DIRECTIONS = ["forward", "backward", "left", "right"]
SEEDS = [0, 1, 2]
MAX_IMPULSE_NS = 32  # tune-push-limit.yaml's push_limit bounds, so the tune's seed-0 probes are shared
TOLERANCE_NS = 1
# The tune's budget (evaluations): each evaluation bisects 4 directions on seed 0 (up to 1 + 4 x 6
# runs); the first is the file's values (the paper's gains), whose seed-0 probes the push-limit of the
# paper's tuning ran already. Budget 2: one point past the paper's, so the tune stays near 2 minutes
# at --jobs 2 (make findings prints each section's wall time).
TUNE_BUDGET = 2
GAIN_KEYS = ["stabilizer.dcm.kp", "stabilizer.dcm.ki", "stabilizer.dcm.kz"]


def seeds(ctx):
    return SEEDS[:1] if ctx.smoke else SEEDS


def directions(ctx):
    return DIRECTIONS[:1] if ctx.smoke else DIRECTIONS


def words(ctx):
    # The smoke run: a two-tread staircase, the push on tread 1, coarse bisection.
    smoke = ["scene.num_steps=2", "simulation.plant.push_tread=1"] if ctx.smoke else []
    return fc.PLANTS[PLANT] + ["scene.engine=bullet"] + smoke


def bisection(ctx):
    return ["--directions", ",".join(directions(ctx)), "--seeds", ",".join(str(s) for s in seeds(ctx)),
            "--max-impulse", str(8 if ctx.smoke else MAX_IMPULSE_NS), "--tolerance", str(8 if ctx.smoke else TOLERANCE_NS)]


def db(ctx):
    return fc.beyond_db(ctx)


def report_dir(ctx):
    return ctx.path("beyond-report")


def budget(ctx):
    return 1 if ctx.smoke else TUNE_BUDGET


def paper_command(ctx):
    # TUNE_FILE is the paper's experiment (its resolved config is CLIMB_FILE's; the tune section aside):
    # the runs are resumed per experiment, so the tune's first evaluation (the file's values) reads
    # these probes of noise seed 0 instead of running them again.
    return [ctx.stairlab, "push-limit", TUNE_FILE] + words(ctx) + ["--db", fc.rel(db(ctx))] + bisection(ctx) + [
        "--jobs", str(ctx.jobs)]


def tune_command(ctx):
    return [ctx.stairlab, "tune", TUNE_FILE] + words(ctx) + ["--budget", str(budget(ctx)), "--db", fc.rel(db(ctx)),
                                                            "--jobs", str(ctx.jobs)]


def tuning(ctx):
    """The push tuning of TUNE_FILE in the database: {"evaluations", "best_index", "best_params",
    "best_objective"} (None when it has not run)."""
    if not os.path.exists(db(ctx)):
        return None
    con = connect_read_only(db(ctx))
    try:
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "tunings" not in tables:
            return None
        row = con.execute("SELECT id, best_evaluation, status FROM tunings WHERE experiment = ?"
                          " AND objective LIKE '%push_impulse_survived_ns%' ORDER BY id DESC", (TUNE_EXPERIMENT,)).fetchone()
        if row is None or row[1] is None:
            return None
        tid, best, status = row
        params, objective = con.execute("SELECT params_json, objective FROM tune_evaluations WHERE tuning_id = ? AND"
                                        " idx = ?", (tid, best)).fetchone()
        first = con.execute("SELECT params_json FROM tune_evaluations WHERE tuning_id = ? AND idx = 0", (tid,)).fetchone()
        count = con.execute("SELECT count(*) FROM tune_evaluations WHERE tuning_id = ?", (tid,)).fetchone()[0]
        evaluations = [(idx, json.loads(p), obj, falls, n) for idx, p, obj, falls, n in con.execute(
            "SELECT idx, params_json, objective, falls, runs FROM tune_evaluations WHERE tuning_id = ? ORDER BY idx",
            (tid,))]
        return {"evaluations": count, "best_index": best, "best_params": json.loads(params),
                "file_params": json.loads(first[0]) if first else {}, "evaluation_rows": evaluations,
                "best_objective": objective, "status": status}
    finally:
        con.close()


def short_key(key):
    return key.rsplit(".", 1)[-1]


def tuned_words(t):
    return [f"{k}={fc.fmt_value(float(t['best_params'][k]))}" for k in GAIN_KEYS if k in t["best_params"]]


def tuned_command(ctx, t):
    gains = tuned_words(t) if t else [f"{k}=BEST" for k in GAIN_KEYS]
    return [ctx.stairlab, "push-limit", TUNE_FILE] + words(ctx) + gains + ["--db", fc.rel(db(ctx))] + bisection(ctx) + [
        "--jobs", str(ctx.jobs)]


def report_command(ctx):
    return [ctx.stairlab, "report", fc.rel(db(ctx)), "--out", fc.rel(report_dir(ctx))]


def stages(ctx):
    def tuned(c):
        t = tuning(c)
        return [fc.Task("push limits of the tuned point", tuned_command(c, t), c.path("logs", "push-2.log"))] if t else []

    return [lambda c: [fc.Task("push limits of the paper's tuning", paper_command(c), c.path("logs", "push-0.log"))],
            lambda c: [fc.Task(f"push tune (budget {budget(c)})", tune_command(c), c.path("logs", "push-1.log"))],
            tuned,
            lambda c: [fc.Task("report of the beyond database", report_command(c), c.path("logs", "push-report.log"))]]


def limit_rows(ctx):
    """TUNE_FILE's push_limits rows of this section's bisection settings, each with its point's
    parameters ("params": every key, from params_json). A point is found by its parameters, not by
    its override words: a row is replaced by the same point's next bisection (UNIQUE(point_hash,
    direction, noise_seed)), whose words may differ (the tune's point spells the file's gains out)."""
    con = connect_read_only(db(ctx))
    try:
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "push_limits" not in tables:
            return []
        out = []
        for row in con.execute("SELECT params_json, direction, noise_seed, push_tread, push_phase, push_duration_s,"
                               " max_impulse_ns, tolerance_ns, survived_ns, fell_ns, probes FROM push_limits"
                               " WHERE experiment = ? ORDER BY id", (TUNE_EXPERIMENT,)):
            r = dict(zip(("params", "direction", "noise_seed", "push_tread", "push_phase", "push_duration_s",
                          "max_impulse_ns", "tolerance_ns", "survived_ns", "fell_ns", "probes"), row))
            try:
                r["params"] = json.loads(r["params"] or "{}")
            except json.JSONDecodeError:
                r["params"] = {}
            out.append(r)
        return out
    finally:
        con.close()


def point_rows(ctx, rows, gains):
    """The rows of the point with these gains ({key: value}) and this section's words and settings."""
    wanted = dict(fc.parse_words(words(ctx)), **{k: [v] for k, v in gains.items()})
    settings = bisection(ctx)
    max_ns, tol = float(settings[settings.index("--max-impulse") + 1]), float(settings[settings.index("--tolerance") + 1])
    return [r for r in rows if fc.same(r["max_impulse_ns"], max_ns) and fc.same(r["tolerance_ns"], tol)
            and all(any(fc.same(r["params"].get(k), v) for v in vs) for k, vs in wanted.items())]


def cell(r):
    if r is None:
        return "–"
    if r["fell_ns"] is None:
        return f">= {fc.fmt_value(r['survived_ns'])}"
    if r["fell_ns"] == 0:
        return "fell unpushed"
    return f"{fc.fmt_value(r['survived_ns'])} ({fc.fmt_value(r['fell_ns'])})"


def limit_table(doc, rows, ctx):
    table, smallest = [], {}
    for d in directions(ctx):
        cells, vals = [], []
        for s in seeds(ctx):
            r = next((x for x in rows if x["direction"] == d and x["noise_seed"] == s), None)
            cells.append(cell(r))
            if r is not None:
                vals.append(r["survived_ns"])
        smallest[d] = min(vals) if vals else None
        table.append([d] + cells + [fc.fmt_value(smallest[d]) if smallest[d] is not None else "–"])
    doc.table(["direction"] + [f"noise seed {s} [N·s]" for s in seeds(ctx)] + ["smallest [N·s]"], table)
    return smallest


def per_seed_text(rows, ctx, d):
    vals = [next((fc.fmt_value(x["survived_ns"]) for x in rows if x["direction"] == d and x["noise_seed"] == s), "–")
            for s in seeds(ctx)]
    return "/".join(vals)


def write(ctx):
    row = {"row": "push", "finding": "the largest push survived at mid single support on the third tread (issue 22 §3)"}
    if not os.path.exists(db(ctx)):
        return None, [row]
    limits = limit_rows(ctx)
    t = tuning(ctx)
    # The paper's tuning: the file's values, where the tune started (its evaluation 0); before the
    # tune has run, the point whose gains are every row's most common (the push-limit of the file).
    paper_gains = {k: v for k, v in (t or {}).get("file_params", {}).items() if k in GAIN_KEYS}
    paper = point_rows(ctx, limits, paper_gains) if paper_gains else [
        r for r in limits if all(fc.same(r["params"].get(k), limits[0]["params"].get(k)) for k in GAIN_KEYS)]
    tuned = point_rows(ctx, limits, {k: t["best_params"][k] for k in GAIN_KEYS if k in t["best_params"]}) if t else []
    if not paper and not tuned:
        return None, [row]
    runs = [r for r in fc.read_beyond_runs(ctx, TUNE_EXPERIMENT) or [] if r.status == "done"]
    doc = Document()
    doc.h(1, "Push robustness on the stairs: the paper's tuning and a push tuning")
    first = (paper or tuned)[0]
    doc.p(f"Generated by `scripts/findings_push.py`. `{TUNE_FILE}` is the paper's experiment (`{CLIMB_FILE}`, the "
          "same resolved config) with a `tune:` section; the paper's tuning is its own values. `stairlab push-limit` bisects the impulse of a "
          f"{fc.fmt_value(first['push_duration_s'])} s push on the body placed by the gait (phase "
          f"{fc.fmt_value(first['push_phase'])} of the first single support on tread {first['push_tread']}: the "
          "`simulation.plant.push_*` defaults) in "
          f"[0, {fc.fmt_value(first['max_impulse_ns'])}] N·s to {fc.fmt_value(first['tolerance_ns'])} N·s, one run per "
          "probe; a survival is no fall to the run's end. Directions in W: forward is up the stairs, left is +y. "
          "Each cell is the largest impulse survived with the smallest that fell in brackets (`>=`: the largest "
          "probed was survived). Every probe is a run of the database, so the report of it "
          f"(`{fc.rel(report_dir(ctx))}/report.md`, its \"Push limits\" and \"Beyond the paper\" sections) and "
          "`stairlab rerun` reproduce each.")
    fc.header(doc, runs,
              [paper_command(ctx), tune_command(ctx), tuned_command(ctx, t), report_command(ctx)])

    doc.h(2, "The paper's tuning")
    paper_small = limit_table(doc, paper, ctx) if paper else {}
    doc.h(2, "The best point of the push tuning")
    tuned_small = {}
    if t:
        same_file = all(fc.same(t["best_params"].get(k), t["file_params"].get(k)) for k in GAIN_KEYS)
        gains = ", ".join(f"{k.rsplit('.', 1)[-1]} {fc.fmt_value(float(t['best_params'][k]))}" for k in GAIN_KEYS
                          if k in t["best_params"])
        doc.p(f"`stairlab tune {TUNE_FILE}` with budget {budget(ctx)} ({t['evaluations']} evaluations, status "
              f"{t['status']}; LN_BOBYQA from the file's values, the paper's gains; each evaluation the smallest limit "
              f"over the four directions on noise seed 0): best evaluation {t['best_index']}, {gains}, smallest limit "
              f"{fc.fmt_value(-t['best_objective']) if t['best_objective'] is not None else '?'} N·s on seed 0."
              + (" Its limits on every seed:" if tuned and not same_file else ""))
        doc.table(["evaluation"] + [short_key(k) for k in GAIN_KEYS] + ["smallest limit on seed 0 [N·s]", "runs",
                                                                        "of them fell"],
                  [[str(idx)] + [fc.fmt_value(float(p[k])) if k in p else "–" for k in GAIN_KEYS]
                   + [fc.fmt_value(-obj) if obj is not None else "?", str(n), str(falls)]
                   for idx, p, obj, falls, n in t["evaluation_rows"]])
        if same_file:
            doc.p("The best point is the file's values, the paper's tuning: its limits on every seed are the first table.")
            tuned = []
        elif tuned:
            tuned_small = limit_table(doc, tuned, ctx)
        else:
            doc.p("*Not measured yet: the push-limit of the tuned point has not run.*")
    else:
        doc.p("*The push tuning has not run.*")

    key = "paper's " + ", ".join(f"{d} {per_seed_text(paper, ctx, d)}" for d in directions(ctx)) + " N·s"
    if t:
        gains = " ".join(f"{k.rsplit('.', 1)[-1]} {fc.fmt_value(float(t['best_params'][k]))}" for k in GAIN_KEYS)
        same_gains = all(fc.same(t["best_params"].get(k), t["file_params"].get(k)) for k in GAIN_KEYS)
        key += ("; tune (budget " + str(budget(ctx)) + ") found " +
                ("no better point than the paper's" if same_gains else
                 f"{gains}: " + ", ".join(f"{d} {per_seed_text(tuned, ctx, d)}" for d in directions(ctx)) + " N·s"
                 if tuned else f"{gains}, not measured on every seed yet"))
    weakest = min((v, d) for d, v in paper_small.items() if v is not None) if any(
        v is not None for v in paper_small.values()) else None
    if weakest:
        doc.p(f"The paper's tuning is weakest {weakest[1]}: {fc.fmt_value(weakest[0])} N·s survived on every seed.")
    if tuned_small and paper_small:
        better = [d for d in directions(ctx) if tuned_small.get(d) is not None and paper_small.get(d) is not None
                  and tuned_small[d] > paper_small[d]]
        worse = [d for d in directions(ctx) if tuned_small.get(d) is not None and paper_small.get(d) is not None
                 and tuned_small[d] < paper_small[d]]
        doc.p("The tuned point's smallest limit over the seeds against the paper's: higher "
              + (", ".join(better) or "in no direction") + "; lower " + (", ".join(worse) or "in no direction") + ".")
    return doc, [dict(row, **{PLANT: fc.verdict_cell("measured", key + f" ({fc.seeds_text(seeds(ctx))})")})]


def outputs(ctx):
    return fc.beyond_db_files(ctx) + [report_dir(ctx)]


SECTION = fc.Section("push", "push.md", stages, write, outputs)
