"""What every section of scripts/findings.py shares: the run context, the task a worker runs, the
plants, reading a results database (the `results` view and each run's stored config), the header
every table carries, the figures' formats and the binomial interval.

No figure is typed here: headers are read from the stored configs, verdicts and figures from the
metrics. The Markdown blocks are the report's (`runner/report/report_document.py`).
"""

import json
import math
import os
import sqlite3
import sys

sys.dont_write_bytecode = True  # no __pycache__ beside the sources of the checkout
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "runner", "report"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from report_data import connect_read_only  # noqa: E402
from report_document import Document, write_atomically  # noqa: E402,F401

# The three plants of "Does the simulation behave like HRP-4?", as override words.
PLANTS = {
    "ideal": ["simulation.plant.model=ideal"],
    "realistic": ["simulation.plant.model=realistic"],
    "rigid": ["simulation.plant.model=realistic", "simulation.plant.ankle.ankle_flexibility=false"],
}
PLANT_KEY = "simulation.plant.model"
FLEX_KEY = "simulation.plant.ankle.ankle_flexibility"
ENGINE_KEY = "scene.engine"
RATE_KEY = "scene.physics_rate_hz"
# The paper's plan at a rise above 0.185 m: the keys the gait derives there
# (runner/experiment/SceneDerivation.cpp), set to their defaults (the paper's values). The swing
# apex is pinned apart, where a finding wants the file's 0.24 m too.
PAPER_HIGH_RISE_PLAN = {"gait.com_lift_before_s": "0.3", "gait.com_lift_after_s": "0.6", "gait.com_height_m": "0.78",
                        "gait.tread_setback_m": "0", "gait.trailing_tread_setback_m": "0",
                        "stabilizer.walking.chest_pitch_rad": "0.2"}
PERIOD_KEY = "simulation.control_period_s"
NOISE_SEED_KEY = "simulation.noise_seed"
SEED_KEY = "simulation.seed"


# beyond.md, pattern.md and push.md (issue 22) fill one database, on which make findings runs
# `stairlab report` (its "Beyond the paper" section); each section selects its own runs from it,
# the unpushed ones by UNPUSHED.
BEYOND_DB = "beyond"
UNPUSHED = "simulation.plant.push_impulse_ns=0"
CLIMB_EXPERIMENT = "paper-airbus-staircase"  # the name of experiments/paper-airbus-staircase.yaml


def beyond_db(ctx):
    return ctx.db(BEYOND_DB)


def read_beyond_runs(ctx, experiment=None):
    """beyond.db's runs, each config once (read_runs)."""
    return read_runs(beyond_db(ctx), experiment, once_per_config=True)


def beyond_db_files(ctx):
    return [beyond_db(ctx) + x for x in ("", "-wal", "-shm")]


class Context:
    """Where a findings run reads and writes, and how big it is."""

    def __init__(self, stairlab, results, out, jobs, smoke, keep_traces):
        self.stairlab = stairlab
        self.results = results
        self.out = out
        self.jobs = jobs
        self.smoke = smoke
        self.keep_traces = keep_traces

    def path(self, *parts):
        return os.path.join(self.results, *parts)

    def db(self, name):
        return self.path(name + ".db")

    def sweep(self, experiment, words, db):
        return [self.stairlab, "sweep", experiment] + list(words) + ["--db", rel(db), "--jobs", "1"]


class Task:
    """One command a worker runs from the repository root, its output to `log`. `skip()` true: it
    is already done (a sweep always runs: it resumes by itself). `after(rc)` runs in the worker
    once the command ended with a status in `ok`, e.g. to measure a trace."""

    def __init__(self, label, argv, log, skip=None, after=None, ok=(0,), env=None):
        self.label, self.argv, self.log = label, [str(a) for a in argv], log
        self.skip, self.after, self.ok, self.env = skip, after, ok, env
        self.rc, self.wall_s, self.skipped = None, 0.0, False


def rel(path):
    """A path as the commands print it: relative to the repository root when inside it."""
    a = os.path.abspath(path)
    return os.path.relpath(a, ROOT) if a.startswith(ROOT + os.sep) else a


def command_text(argv):
    """A command as the documents show it: `stairlab ...`, whichever binary ran it."""
    words = list(argv)
    if words and os.path.basename(words[0]) == "stairlab":
        words[0] = "stairlab"
    return " ".join(w if w and all(c not in w for c in " ()|;&$\"'") else "'" + w + "'" for w in words)


def plant_of(config):
    """ideal, realistic or rigid (realistic without the ankle bushes), from a stored config."""
    if str(config.get(PLANT_KEY, "")) == "ideal":
        return "ideal"
    flex = config.get(FLEX_KEY, True)
    return "rigid" if flex in (False, 0, "false", "0") else "realistic"


class Run:
    """A run of the `results` view: its metrics by name, its stored config (every leaf)."""

    def __init__(self, run_id, status, error, config_hash, config, metrics, git):
        self.id, self.status, self.error, self.hash = run_id, status, error, config_hash
        self.config, self.m, self.git = config, metrics, git

    def get(self, key, default=None):
        return self.config.get(key, default)

    def metric(self, name):
        v = self.m.get(name)
        return v if isinstance(v, (int, float)) else None

    @property
    def fell(self):
        return (self.metric("fell") or 0) >= 0.5

    @property
    def missed(self):
        planned, done = self.metric("steps_planned"), self.metric("steps_completed")
        return planned is not None and done is not None and done < planned

    @property
    def failed(self):
        return self.fell or self.missed

    def outcome(self):
        """'fell (base_tilt at 4.6 s)', '8/10 steps' or '10/10 steps'."""
        steps = f"{fmt_int(self.metric('steps_completed'))}/{fmt_int(self.metric('steps_planned'))} steps"
        if self.fell:
            return f"fell ({self.m.get('fall_reason') or '?'} at {fmt(self.metric('fall_time_s'), 2)} s, {steps})"
        return steps


def metric_columns(con):
    """{metric name: column of the results view} (the view names a column by the key's last
    component, prefixed on a clash; result_columns says which)."""
    try:
        return dict(con.execute("SELECT key, column_name FROM result_columns WHERE source = 'metric'"))
    except sqlite3.Error:
        return {}


def read_runs(db, experiment=None, once_per_config=False):
    """Every run of `db` (None when the file does not exist), done or not, in id order. With
    `once_per_config`, a done run whose config hash an earlier done run has is left out: two sweeps
    with different words can resolve a point to the same config (beyond.db's sweeps do at the paper's
    rise), and each runs it (bit-identical metrics); it is one measurement, not two seeds."""
    if not os.path.exists(db):
        return None
    con = connect_read_only(db)
    con.row_factory = sqlite3.Row
    columns = metric_columns(con)
    extra = {r["id"]: r for r in con.execute("SELECT id, config_json, git_commit, git_dirty FROM runs")}
    where, bound = ("WHERE experiment = ?", (experiment,)) if experiment else ("", ())
    runs = []
    for row in con.execute(f"SELECT * FROM results {where} ORDER BY run_id", bound):
        keys = row.keys()
        metrics = {name: row[col] for name, col in columns.items() if col in keys}
        e = extra[row["run_id"]]
        try:
            config = json.loads(e["config_json"]) if e["config_json"] else {}
        except json.JSONDecodeError:
            config = {}
        git = (e["git_commit"] or "unknown")[:12] + (" (dirty)" if e["git_dirty"] == 1 else "")
        runs.append(Run(row["run_id"], row["status"], row["error"], row["config_hash"], config, metrics, git))
    con.close()
    if once_per_config:
        seen, kept = set(), []
        for r in runs:
            if r.status == "done" and r.hash in seen:
                continue
            if r.status == "done":
                seen.add(r.hash)
            kept.append(r)
        runs = kept
    return runs


def has_metric(db, name):
    if not os.path.exists(db):
        return False
    con = connect_read_only(db)
    try:
        return name in metric_columns(con)
    finally:
        con.close()


def done(runs, **where):
    """The done runs whose config has every `key=value` of `where` (keys with '.' spelled '__')."""
    out = []
    for r in runs or []:
        if r.status != "done":
            continue
        if all(same(r.get(k.replace("__", ".")), v) for k, v in where.items()):
            out.append(r)
    return out


def same(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return str(a).lower() == str(b).lower()
    try:
        return abs(float(a) - float(b)) <= 1e-9 * max(1.0, abs(float(b)))
    except (TypeError, ValueError):
        return str(a) == str(b)


def values(runs, key):
    seen = []
    for r in runs:
        v = r.get(key)
        if not any(same(v, s) for s in seen):
            seen.append(v)
    try:
        return sorted(seen, key=float)
    except (TypeError, ValueError):
        return sorted(seen, key=str)


def value_list(vals):
    """'0-49' for consecutive integers, else '0, 1, 5'."""
    if not vals:
        return "none"
    try:
        ints = [int(float(v)) for v in vals]
        if (all(float(v) == i for v, i in zip(vals, ints)) and len(ints) > 2
                and all(b - a == 1 for a, b in zip(ints, ints[1:]))):
            return f"{ints[0]}–{ints[-1]}"
    except (TypeError, ValueError):
        pass
    return ", ".join(fmt_value(v) for v in vals)


def fmt_value(v):
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def header(doc, runs, commands, note=None):
    """The block above a table: the commands, then plant, engine, physics rate, control period,
    seeds, run counts and the commit, all read from the runs' stored configs."""
    if commands:
        doc.p("Command" + ("s" if len(commands) > 1 else "") + ":")
        doc.code("\n".join(c if isinstance(c, str) else command_text(c) for c in commands))
    if not runs:
        doc.p("*No run in the database: the commands above have not run.*")
        return
    plants = sorted({plant_of(r.config) for r in runs})
    statuses = {}
    for r in runs:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    items = [
        "plant: " + ", ".join(plants) + f" (`{PLANT_KEY}` = " + value_list(values(runs, PLANT_KEY))
        + f", `{FLEX_KEY}` = " + value_list(values(runs, FLEX_KEY)) + ")",
        "engine: " + value_list(values(runs, ENGINE_KEY)),
        "physics rate: " + value_list(values(runs, RATE_KEY)) + " Hz",
        "control period: " + value_list(values(runs, PERIOD_KEY)) + " s",
        f"noise seeds (`{NOISE_SEED_KEY}`): " + value_list(values(runs, NOISE_SEED_KEY))
        + f"; run seeds (`{SEED_KEY}`): " + value_list(values(runs, SEED_KEY)),
        "runs: " + ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
        + "; commit " + ", ".join(sorted({r.git for r in runs})),
    ]
    if note:
        items.append(note)
    doc.items(items)
    errors = [r for r in runs if r.status == "error"]
    if errors:
        doc.p("Errored runs: " + "; ".join(f"run {r.id}: {r.error}" for r in errors[:5]) + ".")


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}"


def fmt_int(v):
    return "?" if v is None else str(int(round(v)))


def pct(a, b):
    """Relative change a -> b in percent, signed text."""
    if a is None or b is None or a == 0:
        return "–"
    return f"{100.0 * (b - a) / a:+.1f} %"


def span(vals, digits=4):
    vals = [v for v in vals if v is not None]
    if not vals:
        return "–"
    lo, hi = min(vals), max(vals)
    return fmt(lo, digits) if fmt(lo, digits) == fmt(hi, digits) else f"{fmt(lo, digits)}–{fmt(hi, digits)}"


def binomial_cdf(k, n, p):
    return sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(k + 1))


def clopper_pearson(k, n, confidence=0.95):
    """Exact (Clopper-Pearson) two-sided interval of a binomial proportion k / n: the p where
    P(X >= k | p) = (1 - confidence) / 2 (low) and P(X <= k | p) = (1 - confidence) / 2 (high),
    by bisection on the binomial distribution function."""
    alpha = (1.0 - confidence) / 2.0

    def root(f, target):  # f decreasing on [0, 1]: the p where it crosses target
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = (lo + hi) / 2.0
            lo, hi = (mid, hi) if f(mid) > target else (lo, mid)
        return (lo + hi) / 2.0

    low = 0.0 if k == 0 else root(lambda p: binomial_cdf(k - 1, n, p), 1.0 - alpha)
    high = 1.0 if k == n else root(lambda p: binomial_cdf(k, n, p), alpha)
    return low, high


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def save_json(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_atomically(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def measure_path(ctx, run, kind):
    return ctx.path("measures", f"{run.hash[:24]}-{kind}.json")


def measures(ctx, run, kind):
    """The trace measures of one run (None when not measured or when the measure failed)."""
    d = load_json(measure_path(ctx, run, kind))
    return d.get("measures") if d else None


def trace_tasks(ctx, db, runs, kind, measure):
    """One `stairlab rerun DB ID --trace` per run not measured yet; `measure(columns, run)` turns
    the trace (scripts/phenomena_trace.py's columns) into the dict kept in results/.../measures/.
    The trace is deleted afterwards unless --keep-traces. A rerun whose metrics differ from the
    stored ones (exit 1) is measured and marked."""
    import phenomena_trace
    tasks = []
    for r in runs:
        out = measure_path(ctx, r, kind)
        trace = ctx.path("traces", f"{r.hash[:24]}-{kind}.csv")

        def after(rc, r=r, out=out, trace=trace):
            try:
                m, error = measure(phenomena_trace.load(trace), r), None
            except (KeyError, StopIteration, ValueError, IndexError, ZeroDivisionError) as e:
                m, error = None, f"{type(e).__name__}: {e}"
            save_json(out, {"kind": kind, "run_hash": r.hash, "rerun_exit": rc, "measures": m, "error": error})
            if not ctx.keep_traces and os.path.exists(trace):
                os.remove(trace)

        os.makedirs(os.path.dirname(trace), exist_ok=True)
        tasks.append(Task(f"{kind} trace of {rel(db)} run {r.id}",
                          [ctx.stairlab, "rerun", rel(db), r.id, "--trace", rel(trace)],
                          ctx.path("logs", f"rerun-{r.hash[:24]}-{kind}.log"),
                          skip=lambda out=out: os.path.exists(out), after=after, ok=(0, 1)))
    return tasks


def rerun_command(db, kind):
    return (f"stairlab rerun {rel(db)} RUN_ID --trace TRACE.csv   "
            f"# every run, then scripts/phenomena_trace.py {kind} on the trace")


def parse_words(words):
    """{key: [values]} of override words `key=value` or `key=a,b,c` (no range/linspace)."""
    out = {}
    for w in words:
        k, _, v = w.partition("=")
        if k.startswith("sweep."):
            continue
        out[k] = v.split(",")
    return out


def select(runs, words):
    """The done runs whose stored config matches every override word (a list: any of its values)."""
    wanted = parse_words(words)
    return [r for r in done(runs) if all(any(same(r.get(k), v) for v in vs) for k, vs in wanted.items())]


class Section:
    """One document of docs/findings: `stages(ctx)` lists functions ctx -> [Task] run one after the
    other (a stage may read what the previous one wrote); `write(ctx)` returns the Document (None:
    nothing to write) and its summary rows ({"row", "finding", plant: cell}); `outputs(ctx)` the
    files --fresh deletes."""

    def __init__(self, name, file, stages, write, outputs):
        self.name, self.file, self.stages, self.write, self.outputs = name, file, stages, write, outputs


def verdict_cell(verdict, key):
    return f"**{verdict}**: {key}" if key else f"**{verdict}**"


def seeds_text(seeds):
    seeds = list(seeds)
    return ("seed " if len(seeds) == 1 else "seeds ") + value_list(seeds) if seeds else "no seed"


def trace_note(ctx, runs, kind):
    """How many of `runs` have their trace measured, and whether the reruns reproduced the stored metrics."""
    entries = [load_json(measure_path(ctx, r, kind)) for r in runs]
    measured = [e for e in entries if e and e.get("measures") is not None]
    differ = [e for e in measured if e.get("rerun_exit") not in (0, None)]
    failed = [e for e in entries if e and e.get("measures") is None]
    text = (f"traces (`{kind}`): {len(measured)} of {len(runs)} runs measured, "
            + ("every rerun bit-identical to its stored metrics" if not differ else
               f"{len(differ)} reruns whose metrics differ from the stored ones (`stairlab rerun` exit 1)"))
    if failed:
        text += f"; {len(failed)} traces the measure refused ({failed[0].get('error')})"
    return text
