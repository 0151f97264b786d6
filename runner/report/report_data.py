"""The runs of a results database as the report reads them (read-only), and the study over them:
axes, groups of axes that move together, the paper's value of each key (its default)."""

import json
import os
import sqlite3
import urllib.parse

HEIGHT_KEY = "scene.step_height_m"
REPLICATE_KEYS = ("simulation.seed", "simulation.noise_seed")
# The tuning the issue names: the gains a report should say were or were not swept.
PAPER_GAIN_KEYS = (
    "stabilizer.dcm.kp", "stabilizer.dcm.ki", "stabilizer.dcm.kz", "stabilizer.dcm.integrator_time_s",
    "stabilizer.admittance.cop_x", "stabilizer.admittance.cop_y", "stabilizer.admittance.dfz",
    "stabilizer.admittance.com_x", "stabilizer.admittance.com_y",
)
# Two stored numbers are the same axis value when they agree to this relative tolerance (values
# come from canonical override text, so equal values are equal bits; this only absorbs printing).
REL_TOL = 1e-9


class InputError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


class Outputs:
    """The metrics of a run as `stairlab outputs --json` lists them (its "metrics" array: key, unit,
    values, doc, wall_clock per metric, in field-list order), read from DIR/outputs.json, which
    `stairlab report` writes beside paper-tuning.json. The report takes metric names and units from
    here rather than from a list of its own."""

    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        try:
            self.metrics = {m["key"]: m for m in data["metrics"]}
        except (KeyError, TypeError):
            raise InputError(f"{path}: expected the JSON of `stairlab outputs --json` (a \"metrics\" list)") from None

    def names(self):
        """Every metric, in field-list order."""
        return list(self.metrics)

    def unit(self, name):
        return self.metrics[name]["unit"]

    def require(self, name, unit):
        """Raises InputError unless `name` is a metric in `unit`."""
        if name not in self.metrics:
            raise InputError(f"metric '{name}' is no output of this stairlab (`stairlab outputs --json`): "
                             "the report's metric roles (report_analysis.py) name it")
        if self.unit(name) != unit:
            raise InputError(f"metric '{name}' is in {self.unit(name) or 'no unit'}, the report expects {unit}")


def same(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return a == b or abs(a - b) <= REL_TOL * max(abs(a), abs(b))
    return a == b


def canonical(v):
    """A hashable key for an axis value: numbers rounded to 12 significant digits."""
    return float(f"{v:.12g}") if isinstance(v, float) else v


def fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def mm(v):
    return f"{1000 * v:.2f}"


def short(key):
    return key.rsplit(".", 1)[-1]


def parse_number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return text


class Run:
    def __init__(self, run_id, experiment, seed, config):
        self.id = run_id
        self.experiment = experiment
        self.seed = seed
        self.config = config
        self.params = {}
        self.metrics = {}

    def metric(self, name, default=None):
        v = self.metrics.get(name, default)
        return v if isinstance(v, float) else default

    @property
    def fell(self):
        return self.metric("fell", 0.0) >= 0.5

    @property
    def climbed(self):
        planned = self.metric("steps_planned")
        completed = self.metric("steps_completed")
        return not self.fell and (planned is None or completed is None or completed >= planned)

    def height(self):
        return canonical(self.params.get(HEIGHT_KEY, self.config.get(HEIGHT_KEY, float("nan"))))


def connect_read_only(path):
    base = "file:" + urllib.parse.quote(os.path.abspath(path))
    try:
        con = sqlite3.connect(base + "?mode=ro", uri=True)
        con.execute("SELECT count(*) FROM sqlite_master").fetchone()
        return con
    except sqlite3.Error:
        return sqlite3.connect(base + "?mode=ro&immutable=1", uri=True)


def load(path, experiment=None):
    """Status counts, done runs and tunings of one experiment (None: all), and every experiment's name."""
    con = connect_read_only(path)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}
    if not {"runs", "experiments", "parameters", "metrics"} <= tables:
        raise InputError(f"{path}: not a stairlab results database (no runs, parameters and metrics tables)")
    names = [r[0] for r in con.execute("SELECT DISTINCT name FROM experiments ORDER BY name")]
    only = " AND e.name = ?" if experiment else ""
    bound = (experiment,) if experiment else ()
    status_counts = dict(con.execute(
        "SELECT r.status, count(*) FROM runs r JOIN experiments e ON e.id = r.experiment_id WHERE 1" + only +
        " GROUP BY r.status ORDER BY r.status", bound))
    runs = {}
    for run_id, name, seed, config_json in con.execute(
            "SELECT r.id, e.name, r.seed, r.config_json FROM runs r JOIN experiments e ON e.id = r.experiment_id"
            " WHERE r.status = 'done'" + only + " ORDER BY r.id", bound):
        try:
            config = json.loads(config_json) if config_json else {}
        except json.JSONDecodeError:
            config = {}
        runs[run_id] = Run(run_id, name, seed, config)
    for run_id, key, value_real, value_text in con.execute(
            "SELECT run_id, key, value_real, value_text FROM parameters ORDER BY run_id, key"):
        if run_id in runs:
            runs[run_id].params[key] = float(value_real) if value_real is not None else value_text
    for run_id, name, value_real, value_text in con.execute(
            "SELECT run_id, name, value_real, value_text FROM metrics ORDER BY run_id, name"):
        if run_id in runs:
            runs[run_id].metrics[name] = float(value_real) if value_real is not None else value_text
    tunings = []
    if {"tunings", "tune_evaluations"} <= tables:
        for tid, tuned, algorithm, objective, status, best in con.execute(
                "SELECT id, experiment, algorithm, objective, status, best_evaluation FROM tunings ORDER BY id"):
            if experiment and tuned != experiment:
                continue
            row = con.execute("SELECT params_json, objective, falls, runs FROM tune_evaluations"
                              " WHERE tuning_id = ? AND idx = ?", (tid, best)).fetchone() if best is not None else None
            count = con.execute("SELECT count(*) FROM tune_evaluations WHERE tuning_id = ?", (tid,)).fetchone()[0]
            params = {}
            if row:
                try:
                    params = {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in json.loads(row[0]).items()}
                except (json.JSONDecodeError, AttributeError):
                    params = {}
            tunings.append({"id": tid, "experiment": tuned, "algorithm": algorithm, "objective": objective,
                            "status": status, "evaluations": count, "best_index": best, "best_params": params,
                            "best_objective": row[1] if row else None, "best_falls": row[2] if row else None})
    con.close()
    return status_counts, [runs[k] for k in sorted(runs)], tunings, names


class Study:
    """The runs with their axes, groups of coupled axes and the paper's values."""

    def __init__(self, runs, defaults):
        self.runs = runs
        self.defaults = {k: parse_number(v) for k, v in defaults.items()}
        keys = sorted({k for r in runs for k in r.params})
        self.axis_values = {}
        for k in keys:
            values = {canonical(r.params[k]) for r in runs if k in r.params}
            if len(values) > 1:
                self.axis_values[k] = sorted(values, key=lambda v: (isinstance(v, str), v))
        self.heights = self.axis_values.get(HEIGHT_KEY) or sorted({r.height() for r in runs}, key=str)
        # Non-gain axes set by the rise alone (a higher swing apex for the higher rises) belong to
        # the rise, not to the design.
        self.companions = [k for k in self.axis_values if k != HEIGHT_KEY and k not in REPLICATE_KEYS
                           and not k.startswith("stabilizer.") and self._set_by_height(k)]
        design = sorted((k for k in self.axis_values
                         if k != HEIGHT_KEY and k not in REPLICATE_KEYS and k not in self.companions),
                        key=lambda k: (PAPER_GAIN_KEYS.index(k) if k in PAPER_GAIN_KEYS else len(PAPER_GAIN_KEYS), k))
        self.groups = self._couple(design)

    def _set_by_height(self, key):
        seen = {}
        return all(seen.setdefault(r.height(), self.value(r, key)) == self.value(r, key) for r in self.runs)

    def value(self, run, key):
        return canonical(run.params.get(key, self.defaults.get(key)))

    def _couple(self, keys):
        """Groups of axes whose values determine each other on every run (zipped axes)."""
        groups = []
        for k in keys:
            for g in groups:
                lead = g[0]
                forward, backward = {}, {}
                ok = True
                for r in self.runs:
                    a, b = self.value(r, lead), self.value(r, k)
                    if forward.setdefault(a, b) != b or backward.setdefault(b, a) != a:
                        ok = False
                        break
                if ok:
                    g.append(k)
                    break
            else:
                groups.append([k])
        return groups

    def group_label(self, g):
        if len(g) == 1:
            return short(g[0])
        return short(g[0]) + " (with " + ", ".join(short(k) for k in g[1:]) + ")"

    def group_of(self, key):
        return next((g for g in self.groups if key in g), None)

    def is_paper(self, run, group):
        return all(same(self.value(run, k), canonical(self.defaults.get(k))) for k in group)

    def others_at_paper(self, run, except_groups):
        return all(self.is_paper(run, g) for g in self.groups if g not in except_groups)

    def design_key(self, run):
        return tuple(self.value(run, g[0]) for g in self.groups)

    def configurations(self, height):
        """{design key: [runs]} at one height."""
        out = {}
        for r in self.runs:
            if same(r.height(), height):
                out.setdefault(self.design_key(r), []).append(r)
        return out

    def paper_design(self):
        return tuple(canonical(self.defaults.get(g[0])) for g in self.groups)

    def describe(self, design):
        if not self.groups:
            return "(no design axis)"
        return ", ".join(f"{short(g[0])} {fmt(v)}" for g, v in zip(self.groups, design))


def load_push_limits(path, experiment=None):
    """The push_limits rows (`stairlab push-limit`, the push objective of `tune`), oldest first; [] without the table."""
    con = connect_read_only(path)
    try:
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "push_limits" not in tables:
            return []
        rows = []
        for (pid, name, point, overrides, direction, seed, tread, phase, duration, max_ns, tol, survived, fell, probes,
             survived_run, fell_run) in con.execute(
                "SELECT id, experiment, point_hash, overrides, direction, noise_seed, push_tread, push_phase,"
                " push_duration_s, max_impulse_ns, tolerance_ns, survived_ns, fell_ns, probes, survived_run_id,"
                " fell_run_id FROM push_limits ORDER BY id"):
            if experiment and name != experiment:
                continue
            rows.append({"id": pid, "experiment": name, "point_hash": point, "overrides": overrides or "",
                         "direction": direction, "noise_seed": seed, "push_tread": tread, "push_phase": phase,
                         "push_duration_s": duration, "max_impulse_ns": max_ns, "tolerance_ns": tol,
                         "survived_ns": survived, "fell_ns": fell, "probes": probes,
                         "survived_run_id": survived_run, "fell_run_id": fell_run})
        return rows
    finally:
        con.close()
