#!/usr/bin/python3
"""Writes the report of a stairlab results database: what the runs say about the paper's tuning
and claims (Caron et al., ICRA 2019), as report.md, one self-contained report.html (plots
embedded as data URIs), report.json (the figures, for tools and tests) and plots/*.png + *.svg.

Run by `stairlab report DB --out DIR`, which checks the database and writes DIR/paper-tuning.json
(every config key's default: the paper's values). The database is opened read-only.

Definitions used throughout:
- a run is a done row of `runs`; it *stands* when fell = 0 and *climbs* when it also completed
  every planned step (steps_completed = steps_planned);
- axes are the config keys whose value differs between runs; simulation.seed and
  simulation.noise_seed are replicate axes, scene.step_height_m the height axis, every other
  axis a design axis; design axes that always move together (cop_x = cop_y) form one group;
- a configuration is one value of every design axis at one height; its replicates are its runs;
- "the paper's" value of a key is its default (paper-tuning.json).

Usage: render_report.py --db DB --out DIR --defaults FILE
Exit status: 0 on success, 2 on bad input.
"""

import argparse
import base64
import html
import json
import math
import os
import re
import sqlite3
import sys
import urllib.parse

PROG = "render_report.py"
DPI = 100

HEIGHT_KEY = "scene.step_height_m"
REPLICATE_KEYS = ("simulation.seed", "simulation.noise_seed")
KP_KEY = "stabilizer.dcm.kp"
COP_KEY = "stabilizer.admittance.cop_x"
COM_KEYS = ("stabilizer.admittance.com_x", "stabilizer.admittance.com_y")
# The tuning the issue names: the gains a report should say were or were not swept.
PAPER_GAIN_KEYS = (
    "stabilizer.dcm.kp", "stabilizer.dcm.ki", "stabilizer.dcm.kz", "stabilizer.dcm.integrator_time_s",
    "stabilizer.admittance.cop_x", "stabilizer.admittance.cop_y", "stabilizer.admittance.dfz",
    "stabilizer.admittance.com_x", "stabilizer.admittance.com_y",
)
TIMING_KEYS = ("gait.single_support_s", "gait.double_support_s", "gait.swing_height_m")
ERROR_METRICS = (("dcm_error_rms_m", "DCM error RMS"), ("zmp_error_rms_m", "ZMP error RMS"))
CONFIDENCE = 0.95
MAX_MAP_PAIRS = 6
# Two stored numbers are the same axis value when they agree to this relative tolerance (values
# come from canonical override text, so equal values are equal bits; this only absorbs printing).
REL_TOL = 1e-9


class InputError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


try:
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "stairlab-report"
    import matplotlib.pyplot as plt
except ImportError:
    print(f"{PROG}: error: python3-matplotlib is not installed: run scripts/install-deps.sh", file=sys.stderr)
    sys.exit(2)


# Statistics

def student_t_cdf(t, df):
    """P(T <= t) for Student's t with df degrees of freedom, by Simpson's rule on the density."""
    if t < 0:
        return 1.0 - student_t_cdf(-t, df)
    log_c = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def density(x):
        return math.exp(log_c - (df + 1) / 2 * math.log1p(x * x / df))

    n = 2000
    h = t / n
    s = density(0.0) + density(t)
    for i in range(1, n):
        s += (4 if i % 2 else 2) * density(i * h)
    return 0.5 + s * h / 3


def student_t_quantile(p, df):
    """The t with student_t_cdf(t, df) = p, p in (0.5, 1), by bisection."""
    low, high = 0.0, 1.0
    while student_t_cdf(high, df) < p:
        high *= 2
    for _ in range(60):
        mid = 0.5 * (low + high)
        if student_t_cdf(mid, df) < p:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def mean(values):
    return sum(values) / len(values)


def sample_variance(values):
    m = mean(values)
    return sum((v - m) ** 2 for v in values) / (len(values) - 1)


def difference_interval(off, on, paired):
    """Mean of off - on and its CONFIDENCE interval. paired: lists aligned by seed (t on the
    differences, n - 1 degrees of freedom); else Welch's unequal-variance t. None when too few."""
    if paired:
        d = [a - b for a, b in zip(off, on)]
        if len(d) < 2:
            return None
        m = mean(d)
        se = math.sqrt(sample_variance(d) / len(d))
        df = len(d) - 1
        method = f"paired t, {len(d)} seeds"
    else:
        if len(off) < 2 or len(on) < 2:
            return None
        m = mean(off) - mean(on)
        va, vb = sample_variance(off) / len(off), sample_variance(on) / len(on)
        se = math.sqrt(va + vb)
        df = (va + vb) ** 2 / ((va ** 2 / (len(off) - 1)) + (vb ** 2 / (len(on) - 1))) if se > 0 else len(off) + len(on) - 2
        method = f"Welch t, {len(off)} and {len(on)} runs"
    half = student_t_quantile(0.5 + CONFIDENCE / 2, df) * se if se > 0 else 0.0
    return {"mean_difference": m, "ci_low": m - half, "ci_high": m + half, "n": len(off), "method": method,
            "degenerate": se == 0}


def pareto_front(points):
    """Indices of the points (tuples, all minimised) that no other point dominates."""
    front = []
    for i, p in enumerate(points):
        dominated = any(all(q[k] <= p[k] for k in range(len(p))) and any(q[k] < p[k] for k in range(len(p)))
                        for j, q in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return front


# Values and text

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


# Loading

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


def load(path):
    con = connect_read_only(path)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}
    if not {"runs", "experiments", "parameters", "metrics"} <= tables:
        raise InputError(f"{path}: not a stairlab results database (no runs, parameters and metrics tables)")
    status_counts = dict(con.execute("SELECT status, count(*) FROM runs GROUP BY status ORDER BY status"))
    runs = {}
    for run_id, name, seed, config_json in con.execute(
            "SELECT r.id, e.name, r.seed, r.config_json FROM runs r JOIN experiments e ON e.id = r.experiment_id"
            " WHERE r.status = 'done' ORDER BY r.id"):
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
        for tid, experiment, algorithm, objective, status, best in con.execute(
                "SELECT id, experiment, algorithm, objective, status, best_evaluation FROM tunings ORDER BY id"):
            row = con.execute("SELECT params_json, objective, falls, runs FROM tune_evaluations"
                              " WHERE tuning_id = ? AND idx = ?", (tid, best)).fetchone() if best is not None else None
            count = con.execute("SELECT count(*) FROM tune_evaluations WHERE tuning_id = ?", (tid,)).fetchone()[0]
            params = {}
            if row:
                try:
                    params = {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in json.loads(row[0]).items()}
                except (json.JSONDecodeError, AttributeError):
                    params = {}
            tunings.append({"id": tid, "experiment": experiment, "algorithm": algorithm, "objective": objective,
                            "status": status, "evaluations": count, "best_index": best, "best_params": params,
                            "best_objective": row[1] if row else None, "best_falls": row[2] if row else None})
    con.close()
    return status_counts, [runs[k] for k in sorted(runs)], tunings


# Analysis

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


def summarize(runs):
    out = {"runs": len(runs), "falls": sum(r.fell for r in runs), "climbed": sum(r.climbed for r in runs)}
    for name, _ in ERROR_METRICS:
        values = [r.metric(name) for r in runs if r.metric(name) is not None]
        out[name] = mean(values) if values else None
    return out


def rank_and_front(study, tuned_designs):
    """Per height: the paper's rank per metric among configurations and the Pareto front of
    (falls fraction, DCM error, ZMP error)."""
    result = []
    paper = study.paper_design()
    for h in study.heights:
        configs = study.configurations(h)
        if len(configs) < 2:
            continue
        keys = sorted(configs, key=str)
        stats = {k: summarize(configs[k]) for k in keys}
        points = [(stats[k]["falls"] / stats[k]["runs"], stats[k]["dcm_error_rms_m"] or math.inf,
                   stats[k]["zmp_error_rms_m"] or math.inf) for k in keys]
        front = [keys[i] for i in pareto_front(points)]
        entry = {"height_m": h, "configurations": len(keys), "front": front, "stats": stats, "ranks": {}}
        paper_key = next((k for k in keys if all(same(a, b) for a, b in zip(k, paper))), None)
        entry["paper"] = paper_key
        entry["tuned"] = [k for k in keys if k in tuned_designs]
        if paper_key is not None:
            for name, _ in ERROR_METRICS:
                def order(k):
                    s = stats[k]
                    return (s["falls"] / s["runs"], s[name] if s[name] is not None else math.inf)
                p = order(paper_key)
                better = sum(1 for k in keys if k != paper_key and order(k) < p)
                worse = sum(1 for k in keys if k != paper_key and order(k) > p)
                entry["ranks"][name] = {"rank": better + 1, "of": len(keys),
                                        "percentile": 100.0 * worse / (len(keys) - 1)}
        result.append(entry)
    return result


def com_admittance(study):
    """Fig. 4: per height and metric, A_com off (both 0) minus on (the paper's), other axes at
    the paper's values; paired by seed when both sides have the same seeds."""
    com = study.group_of(COM_KEYS[0])
    if com is None:
        return None
    rows = []
    for h in study.heights:
        on, off = {}, {}
        for r in study.runs:
            if not same(r.height(), h) or not study.others_at_paper(r, [com]):
                continue
            if study.is_paper(r, com):
                on[r.seed] = r
            elif all(same(study.value(r, k), 0.0) for k in com):
                off[r.seed] = r
        if not on or not off:
            continue
        seeds = sorted(set(on) & set(off))
        paired = len(seeds) >= 2
        for name, label in ERROR_METRICS:
            if paired:
                a = [off[s].metric(name) for s in seeds]
                b = [on[s].metric(name) for s in seeds]
            else:
                a = [r.metric(name) for r in off.values()]
                b = [r.metric(name) for r in on.values()]
            if None in a or None in b:
                continue
            ci = difference_interval(a, b, paired)
            row = {"height_m": h, "metric": name, "label": label, "off_mean": mean(a), "on_mean": mean(b),
                   "runs_off": len(a), "runs_on": len(b), "falls_off": sum(r.fell for r in off.values()),
                   "falls_on": sum(r.fell for r in on.values()), "interval": ci,
                   "run_on": min(r.id for r in on.values()), "run_off": min(r.id for r in off.values())}
            if ci is None:
                row["verdict"] = "not enough replicates"
            elif ci["degenerate"]:
                row["verdict"] = "replicates identical (the seeds change nothing): no interval"
            elif ci["ci_low"] > 0:
                row["verdict"] = "agrees: A_com lowers the error"
            elif ci["ci_high"] < 0:
                row["verdict"] = "disagrees: A_com raises the error"
            else:
                row["verdict"] = "inconclusive: the interval contains 0"
            falls_off, falls_on = row["falls_off"], row["falls_on"]
            if falls_off != falls_on:
                row["verdict"] += f"; falls off {falls_off}/{len(off)}, on {falls_on}/{len(on)}"
            rows.append(row)
    return rows


def stability_boundary(study):
    """Per height and A_cop value: the highest kp below which every run stood, the first kp with a
    fall, other axes at the paper's values."""
    kp, cop = study.group_of(KP_KEY), study.group_of(COP_KEY)
    if kp is None or cop is None or kp is cop:
        return None
    out = []
    for h in study.heights:
        cells = {}
        for r in study.runs:
            if same(r.height(), h) and study.others_at_paper(r, [kp, cop]):
                cells.setdefault((study.value(r, COP_KEY), study.value(r, KP_KEY)), []).append(r)
        cops = sorted({c for c, _ in cells})
        kps = sorted({k for _, k in cells})
        if len(cops) < 2 or len(kps) < 2:
            continue
        lines = []
        for c in cops:
            tested = sorted(k for cc, k in cells if cc == c)
            first_fall = next((k for k in tested if any(r.fell for r in cells[(c, k)])), None)
            stable = [k for k in tested if first_fall is None or k < first_fall]
            fall_runs = [r.id for r in cells[(c, first_fall)] if r.fell] if first_fall is not None else []
            lines.append({"a_cop": c, "kp_tested": tested, "kp_stable_up_to": stable[-1] if stable else None,
                          "kp_first_fall": first_fall, "fall_runs": fall_runs,
                          "falls": sum(r.fell for k in tested for r in cells[(c, k)]),
                          "runs": sum(len(cells[(c, k)]) for k in tested)})
        limits = [math.inf if l["kp_first_fall"] is None else l["kp_first_fall"] for l in lines]
        if all(math.isinf(x) for x in limits):
            verdict = f"cannot say: no fall up to kp {fmt(kps[-1])} at any A_cop"
        elif all(a >= b for a, b in zip(limits, limits[1:])) and limits[0] > limits[-1]:
            verdict = "agrees: the first unstable kp is lower at larger A_cop"
        elif limits[0] > limits[-1]:
            verdict = ("partly: the smallest A_cop tolerates the highest kp, but the first unstable kp is not "
                       "monotone in between")
        elif limits[0] < limits[-1]:
            verdict = "disagrees: the largest A_cop tolerates a higher kp than the smallest"
        else:
            verdict = "inconclusive: the same first unstable kp at the smallest and largest A_cop"
        if any(len(cells[(l["a_cop"], l["kp_first_fall"])]) == 1 for l in lines if l["kp_first_fall"] is not None):
            verdict += " (one run per cell: a seed-dependent fall moves the boundary)"
        out.append({"height_m": h, "lines": lines, "verdict": verdict, "cells": cells})
    return out


def highest_step(study, design_match, label):
    """The highest rise every run of the matching configuration climbed, with every lower tested rise
    climbed too; the lowest it failed; the timing read from its runs."""
    per_height = {}
    for r in study.runs:
        if design_match(r):
            per_height.setdefault(r.height(), []).append(r)
    if not per_height:
        return None
    heights = sorted(per_height)
    climbed_all = [h for h in heights if all(r.climbed for r in per_height[h])]
    failed = [h for h in heights if h not in climbed_all]
    highest = climbed_all[-1] if climbed_all else None
    lowest_fail = failed[0] if failed else None
    timing = {}
    for k in TIMING_KEYS:
        values = {canonical(r.config.get(k, r.params.get(k))) for rs in per_height.values() for r in rs}
        timing[short(k)] = ", ".join(fmt(v) for v in sorted(values, key=str))
    return {"label": label, "heights": heights, "highest_climbed_m": highest, "lowest_failed_m": lowest_fail,
            "failed_m": failed,
            "per_height": {h: (sum(r.climbed for r in per_height[h]), len(per_height[h])) for h in heights},
            "runs": {h: min(r.id for r in per_height[h]) for h in heights}, "timing": timing}


# Plots

class Plots:
    def __init__(self, out_dir):
        self.dir = os.path.join(out_dir, "plots")
        os.makedirs(self.dir, exist_ok=True)
        self.written = []

    def save(self, fig, name):
        png = os.path.join(self.dir, name + ".png")
        fig.savefig(png, dpi=DPI, metadata={"Software": None})
        fig.savefig(os.path.join(self.dir, name + ".svg"), metadata={"Date": None})
        plt.close(fig)
        self.written.append(name)
        return name


def grid_shape(n):
    cols = min(n, 3)
    return (n + cols - 1) // cols, cols


def log_axis(values):
    positive = [v for v in values if isinstance(v, float) and v > 0]
    return len(positive) == len(values) and max(positive) / min(positive) >= 10


def plot_success_maps(study, plots):
    pairs = [(a, b) for i, a in enumerate(study.groups) for b in study.groups[i + 1:]]
    made = []
    for ga, gb in pairs:
        if len(made) >= MAX_MAP_PAIRS:
            made.append((None, ga, gb, 0))
            continue
        selected = [r for r in study.runs if study.others_at_paper(r, [ga, gb])]
        xs = sorted({study.value(r, ga[0]) for r in selected}, key=str)
        ys = sorted({study.value(r, gb[0]) for r in selected}, key=str)
        heights = [h for h in study.heights if any(same(r.height(), h) for r in selected)]
        if len(xs) < 2 or len(ys) < 2 or any(isinstance(v, str) for v in xs + ys):
            continue
        xs, ys = sorted(xs), sorted(ys)
        rows, cols = grid_shape(len(heights))
        fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.2 * rows), squeeze=False)
        px, py = canonical(study.defaults.get(ga[0])), canonical(study.defaults.get(gb[0]))
        for i, h in enumerate(heights):
            ax = axes[i // cols][i % cols]
            grid = [[math.nan] * len(xs) for _ in ys]
            for yi, y in enumerate(ys):
                for xi, x in enumerate(xs):
                    cell = [r for r in selected if same(r.height(), h) and same(study.value(r, ga[0]), x)
                            and same(study.value(r, gb[0]), y)]
                    if cell:
                        stood = sum(not r.fell for r in cell)
                        grid[yi][xi] = stood / len(cell)
                        ax.text(xi, yi, f"{stood}/{len(cell)}", ha="center", va="center", fontsize=7)
            ax.imshow(grid, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
            if any(same(px, x) for x in xs) and any(same(py, y) for y in ys):
                pxi = next(j for j, x in enumerate(xs) if same(px, x))
                pyi = next(j for j, y in enumerate(ys) if same(py, y))
                ax.plot([pxi], [pyi], marker="*", markersize=16, markerfacecolor="none", markeredgecolor="black")
            ax.set_xticks(range(len(xs)), [fmt(x) for x in xs], fontsize=7)
            ax.set_yticks(range(len(ys)), [fmt(y) for y in ys], fontsize=7)
            ax.set_xlabel(study.group_label(ga), fontsize=8)
            ax.set_ylabel(study.group_label(gb), fontsize=8)
            ax.set_title(f"rise {fmt(h)} m", fontsize=9)
        for j in range(len(heights), rows * cols):
            axes[j // cols][j % cols].axis("off")
        fig.suptitle(f"stood (fell = 0) / runs: {short(ga[0])} x {short(gb[0])}; star: the paper's", fontsize=9)
        fig.tight_layout()
        name = plots.save(fig, f"success-{short(ga[0])}-{short(gb[0])}")
        made.append((name, ga, gb, len(heights)))
    return made


def plot_tracking(study, plots):
    made = []
    for g in study.groups:
        selected = [r for r in study.runs if study.others_at_paper(r, [g])]
        xs = sorted({study.value(r, g[0]) for r in selected}, key=str)
        if len(xs) < 2 or any(isinstance(v, str) for v in xs):
            continue
        fig, axes = plt.subplots(1, len(ERROR_METRICS), figsize=(4.2 * len(ERROR_METRICS), 3.2), squeeze=False)
        for ax, (name, label) in zip(axes[0], ERROR_METRICS):
            for h in study.heights:
                pts = []
                for x in sorted(xs):
                    cell = [r for r in selected if same(r.height(), h) and same(study.value(r, g[0]), x)
                            and r.metric(name) is not None]
                    if cell:
                        pts.append((x, 1000 * mean([r.metric(name) for r in cell]), any(r.fell for r in cell)))
                if not pts:
                    continue
                line, = ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3, linewidth=1,
                                label=f"{fmt(h)} m")
                falls = [p for p in pts if p[2]]
                if falls:
                    ax.plot([p[0] for p in falls], [p[1] for p in falls], linestyle="none", marker="x",
                            markersize=8, color=line.get_color())
            paper = study.defaults.get(g[0])
            if isinstance(paper, float):
                ax.axvline(paper, color="grey", linestyle=":", linewidth=1)
            if log_axis(xs):
                ax.set_xscale("log")
            ax.set_xlabel(study.group_label(g), fontsize=8)
            ax.set_ylabel(f"{label} (mm)", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[0][0].legend(fontsize=7, title="rise", title_fontsize=7)
        fig.suptitle(f"tracking errors against {short(g[0])} (mean over replicates; x: a fall; dotted: the paper's)",
                     fontsize=9)
        fig.tight_layout()
        made.append((plots.save(fig, f"tracking-{short(g[0])}"), g))
    return made


def plot_pareto(study, ranks, plots):
    if not ranks:
        return None
    rows, cols = grid_shape(len(ranks))
    fig, axes = plt.subplots(rows, cols, figsize=(3.8 * cols, 3.3 * rows), squeeze=False)
    for i, entry in enumerate(ranks):
        ax = axes[i // cols][i % cols]
        for k, s in entry["stats"].items():
            if s["dcm_error_rms_m"] is None or s["zmp_error_rms_m"] is None:
                continue
            x, y = 1000 * s["dcm_error_rms_m"], 1000 * s["zmp_error_rms_m"]
            fell = s["falls"] > 0
            on_front = k in entry["front"]
            ax.plot([x], [y], marker="x" if fell else "o", markersize=5 if on_front else 3, linestyle="none",
                    color="#d62728" if fell else ("#1f77b4" if on_front else "#9a9a9a"))
            if k == entry["paper"]:
                ax.plot([x], [y], marker="*", markersize=14, markerfacecolor="none", markeredgecolor="black")
            if k in entry["tuned"]:
                ax.plot([x], [y], marker="D", markersize=10, markerfacecolor="none", markeredgecolor="#2ca02c")
        ax.set_xlabel("DCM error RMS (mm)", fontsize=8)
        ax.set_ylabel("ZMP error RMS (mm)", fontsize=8)
        ax.set_title(f"rise {fmt(entry['height_m'])} m, {entry['configurations']} configurations", fontsize=9)
        ax.tick_params(labelsize=7)
    for j in range(len(ranks), rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("configurations: blue = Pareto front (falls, DCM, ZMP), x = fell, star = paper's, diamond = tuned",
                 fontsize=9)
    fig.tight_layout()
    return plots.save(fig, "pareto")


def plot_com_admittance(rows, plots):
    if not rows:
        return None
    fig, axes = plt.subplots(1, len(ERROR_METRICS), figsize=(4.2 * len(ERROR_METRICS), 3.2), squeeze=False)
    for ax, (name, label) in zip(axes[0], ERROR_METRICS):
        sel = [r for r in rows if r["metric"] == name]
        hs = [r["height_m"] for r in sel]
        ax.axhline(0, color="grey", linewidth=0.8)
        for r in sel:
            ci = r["interval"]
            if ci is None:
                ax.plot([r["height_m"]], [1000 * (r["off_mean"] - r["on_mean"])], marker="o", color="#9a9a9a")
            else:
                m = 1000 * ci["mean_difference"]
                ax.errorbar([r["height_m"]], [m], yerr=[[m - 1000 * ci["ci_low"]], [1000 * ci["ci_high"] - m]],
                            marker="o", color="#1f77b4", capsize=3)
        ax.set_xticks(hs, [fmt(h) for h in hs], fontsize=7)
        ax.set_xlabel("rise (m)", fontsize=8)
        ax.set_ylabel(f"{label}: off - on (mm)", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"Fig. 4 claim: A_com off minus on, mean and {int(CONFIDENCE * 100)} % interval (> 0: A_com helps)",
                 fontsize=9)
    fig.tight_layout()
    return plots.save(fig, "com-admittance")


def plot_boundary(boundary, plots):
    if not boundary:
        return None
    rows, cols = grid_shape(len(boundary))
    fig, axes = plt.subplots(rows, cols, figsize=(3.8 * cols, 3.3 * rows), squeeze=False)
    for i, b in enumerate(boundary):
        ax = axes[i // cols][i % cols]
        for (c, k), cell in sorted(b["cells"].items()):
            fell = any(r.fell for r in cell)
            ax.plot([k], [c], marker="x" if fell else "o", linestyle="none", color="#d62728" if fell else "#2ca02c")
        bx, by = [], []
        for line in b["lines"]:
            if line["kp_first_fall"] is not None and line["kp_stable_up_to"] is not None:
                bx.append(math.sqrt(line["kp_first_fall"] * line["kp_stable_up_to"]))
                by.append(line["a_cop"])
        if bx:
            ax.plot(bx, by, color="black", linewidth=1, linestyle="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("kp (1/s)", fontsize=8)
        ax.set_ylabel("A_cop (rad/(N m s))", fontsize=8)
        ax.set_title(f"rise {fmt(b['height_m'])} m", fontsize=9)
        ax.tick_params(labelsize=7)
    for j in range(len(boundary), rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("kp x A_cop: o stood, x fell; dashed: the measured boundary", fontsize=9)
    fig.tight_layout()
    return plots.save(fig, "stability-boundary")


# The document: blocks rendered to Markdown and to HTML

class Document:
    def __init__(self):
        self.blocks = []

    def h(self, level, text):
        self.blocks.append(("h", level, text))

    def p(self, text):
        self.blocks.append(("p", text))

    def items(self, items):
        if items:
            self.blocks.append(("list", list(items)))

    def table(self, headers, rows):
        self.blocks.append(("table", headers, rows))

    def image(self, name, caption):
        self.blocks.append(("img", name, caption))

    def code(self, text):
        self.blocks.append(("code", text))

    def markdown(self):
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "list":
                out.append("\n".join("- " + i for i in b[1]))
            elif b[0] == "table":
                out.append("\n".join(["| " + " | ".join(b[1]) + " |", "|" + "---|" * len(b[1])] +
                                     ["| " + " | ".join(str(c) for c in row) + " |" for row in b[2]]))
            elif b[0] == "img":
                out.append(f"![{b[2]}](plots/{b[1]}.png)\n\n{b[2]} ([SVG](plots/{b[1]}.svg))")
            elif b[0] == "code":
                out.append("    " + b[1].replace("\n", "\n    "))
        return "\n\n".join(out) + "\n"

    def html(self, plot_dir, title):
        def inline(text):
            t = html.escape(text, quote=False)
            t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
            return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)

        out = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
               "<style>body{font-family:sans-serif;max-width:70em;margin:auto;padding:1em}"
               "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
               "font-size:90%}img{max-width:100%}pre{background:#f4f4f4;padding:0.5em}</style></head><body>"]
        for b in self.blocks:
            if b[0] == "h":
                out.append(f"<h{b[1]}>{inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                out.append(f"<p>{inline(b[1])}</p>")
            elif b[0] == "list":
                out.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in b[1]) + "</ul>")
            elif b[0] == "table":
                out.append("<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in b[1]) + "</tr>" +
                           "".join("<tr>" + "".join(f"<td>{inline(str(c))}</td>" for c in row) + "</tr>"
                                   for row in b[2]) + "</table>")
            elif b[0] == "img":
                with open(os.path.join(plot_dir, b[1] + ".png"), "rb") as f:
                    data = base64.b64encode(f.read()).decode("ascii")
                out.append(f"<figure><img alt=\"{html.escape(b[2])}\" src=\"data:image/png;base64,{data}\">"
                           f"<figcaption>{inline(b[2])}</figcaption></figure>")
            elif b[0] == "code":
                out.append(f"<pre>{html.escape(b[1])}</pre>")
        out.append("</body></html>")
        return "\n".join(out) + "\n"


def write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def rerun(db, run_id):
    return f"`stairlab rerun {db} {run_id}`"


def interval_text(ci, scale=1000.0, unit="mm"):
    return (f"{ci['mean_difference'] * scale:+.2f} {unit} [{ci['ci_low'] * scale:+.2f}, {ci['ci_high'] * scale:+.2f}]"
            f" ({ci['method']})")


def build(db, out_dir, status_counts, runs, tunings, defaults):
    doc = Document()
    summary = {"database": db, "status_counts": status_counts, "done_runs": len(runs)}
    doc.h(1, f"stairlab report: `{db}`")
    counts = ", ".join(f"{n} {s}" for s, n in sorted(status_counts.items())) or "no runs"
    experiments = sorted({r.experiment for r in runs})
    plants = {}
    for r in runs:
        key = (str(r.config.get("simulation.plant.model", "ideal")), fmt(r.config.get("scene.physics_rate_hz", "?")),
               fmt(r.config.get("simulation.control_period_s", "?")))
        plants[key] = plants.get(key, 0) + 1
    summary["plants"] = [{"plant": k[0], "physics_rate_hz": k[1], "control_period_s": k[2], "runs": n}
                         for k, n in sorted(plants.items())]
    doc.p(f"Runs in the database: {counts}. Experiments: {', '.join(experiments) or 'none'}.")
    if plants:
        doc.p("Plant: " + "; ".join(f"**{k[0]}** at {k[1]} Hz physics, control period {k[2]} s ({n} runs)"
                                     for k, n in sorted(plants.items())) + " (read from the stored configs).")
    if not runs:
        doc.p("The database holds no finished run: there is nothing to report. Run a sweep into it first, "
              "e.g. `scripts/paper-claims.sh`.")
        return doc, summary
    if len(runs) == 1:
        r = runs[0]
        doc.p("The database holds one finished run: there is nothing to compare it with, so no map, rank, "
              "front, interval or boundary can be given. Its metrics:")
        doc.table(["metric", "value"], [[k, fmt(v)] for k, v in sorted(r.metrics.items())])
        doc.p(f"Reproduce it: {rerun(db, r.id)}.")
        summary["single_run"] = r.id
        return doc, summary

    study = Study(runs, defaults)
    plots = Plots(out_dir)
    summary["axes"] = {k: v for k, v in study.axis_values.items()}
    summary["groups"] = study.groups

    tuned_designs, tuned_runs = set(), []
    for t in tunings:
        if t["best_params"]:
            match = [r for r in runs if all(same(canonical(study.value(r, k)), canonical(v))
                                            for k, v in t["best_params"].items())]
            tuned_runs += match
            tuned_designs |= {study.design_key(r) for r in match}
    ranks = rank_and_front(study, tuned_designs)
    fig4 = com_admittance(study)
    boundary = stability_boundary(study)
    paper_step = highest_step(study, lambda r: study.others_at_paper(r, []), "the paper's tuning")
    tuned_step = (highest_step(study, lambda r: study.design_key(r) in tuned_designs, "the tuned gains")
                  if tuned_designs else None)

    doc.h(2, "Headline")
    headline = []
    if paper_step:
        climbed = ", ".join(f"{fmt(h)} m {c}/{n}" for h, (c, n) in paper_step["per_height"].items())
        verdict = ("climbs every tested rise" if not paper_step["failed_m"] else
                   f"highest rise climbed by every run {fmt(paper_step['highest_climbed_m']) if paper_step['highest_climbed_m'] is not None else 'none'}"
                   f" m; some run failed at {', '.join(fmt(h) for h in paper_step['failed_m'])} m")
        at_paper_rise = paper_step["per_height"].get(0.185)
        agrees = ("not tested at 0.185 m" if at_paper_rise is None else
                  "yes" if at_paper_rise[0] == at_paper_rise[1] else "no")
        headline.append(["the paper's tuning climbs stairs (0.185 m rises)", f"{verdict} (climbed/runs: {climbed})",
                         agrees])
    if tuned_step:
        highest = tuned_step["highest_climbed_m"]
        headline.append(["(the highest rise: the paper's tuning against the tuned gains)",
                         f"paper's: {fmt(paper_step['highest_climbed_m']) if paper_step and paper_step['highest_climbed_m'] is not None else 'none'} m; "
                         f"tuned: {fmt(highest) if highest is not None else 'none'} m"
                         + ("" if tuned_step["failed_m"] else " (climbed every rise it ran)"), "(no claim)"])
    if fig4:
        for name, label in ERROR_METRICS:
            sel = [r for r in fig4 if r["metric"] == name]
            if sel:
                text = "; ".join(f"{fmt(r['height_m'])} m: " + (interval_text(r["interval"]) if r["interval"] else
                                                                 f"{1000 * (r['off_mean'] - r['on_mean']):+.2f} mm, 1 run")
                                 for r in sel)
                verdicts = sorted({r["verdict"].split(":")[0] for r in sel})
                headline.append([f"Fig. 4: A_com (20, 10) lowers the {label} against (0, 0) (off - on, {int(CONFIDENCE * 100)} % interval)",
                                 text, ", ".join(verdicts)])
    if boundary:
        for b in boundary:
            text = "; ".join(f"A_cop {fmt(l['a_cop'])}: " + (f"first fall at kp {fmt(l['kp_first_fall'])}"
                                                            if l["kp_first_fall"] is not None else
                                                            f"no fall up to kp {fmt(l['kp_tested'][-1])}")
                             for l in b["lines"])
            headline.append([f"conclusion: a lower A_cop lets kp rise further ({fmt(b['height_m'])} m)", text,
                             b["verdict"].split(":")[0]])
    for entry in ranks:
        if entry["ranks"]:
            text = "; ".join(f"{label}: rank {entry['ranks'][n]['rank']} of {entry['ranks'][n]['of']}"
                             f" (better than {entry['ranks'][n]['percentile']:.0f} % of the others)"
                             for n, label in ERROR_METRICS if n in entry["ranks"])
            on_front = "on" if entry["paper"] in entry["front"] else "off"
            headline.append([f"the paper's tuning among the configurations run ({fmt(entry['height_m'])} m)",
                             f"{text}; {on_front} the Pareto front", "(no claim)"])
    if headline:
        doc.table(["claim", "measured here", "agrees?"], headline)
    summary["headline"] = headline

    doc.h(2, "Axes")
    doc.p("Design axes (one group per line; grouped axes always moved together), with the paper's value:")
    doc.items(f"`{study.group_label(g)}`: " + ", ".join(fmt(v) for v in study.axis_values[g[0]]) +
              f" (paper: {fmt(study.defaults.get(g[0], '?'))})" for g in study.groups)
    if HEIGHT_KEY in study.axis_values:
        doc.p("Rises: " + ", ".join(fmt(h) for h in study.heights) + " m.")
    for k in study.companions:
        by_height = {}
        for r in runs:
            by_height.setdefault(r.height(), study.value(r, k))
        doc.p(f"`{k}` went with the rise: " + ", ".join(f"{fmt(v)} at {fmt(h)} m" for h, v in sorted(by_height.items()))
              + ".")
    replicates = {}
    for r in runs:
        replicates.setdefault((r.height(), study.design_key(r)), []).append(r)
    sizes = sorted({len(v) for v in replicates.values()})
    doc.p(f"{len(replicates)} configurations (design point x rise), {len(runs)} runs; replicates per configuration: "
          + ", ".join(str(s) for s in sizes) + ".")

    doc.h(2, "Success maps")
    maps = plot_success_maps(study, plots)
    maps_left_off = [m for m in maps if m[0] is None]
    maps = [m for m in maps if m[0] is not None]
    if not maps:
        doc.p("No pair of design axes with two or more values each (other axes at the paper's values): no map.")
    for name, ga, gb, _ in maps:
        doc.image(name, f"Runs that stood (fell = 0) over {study.group_label(ga)} x {study.group_label(gb)}, per rise, "
                        "other axes at the paper's values; the star is the paper's tuning.")

    doc.h(2, "Tracking errors against each swept gain")
    tracking = plot_tracking(study, plots)
    if not tracking:
        doc.p("No design axis with two or more values (others at the paper's): no curve.")
    for name, g in tracking:
        doc.image(name, f"DCM and ZMP error RMS against {study.group_label(g)}, per rise, other axes at the paper's values.")

    doc.h(2, "Where the paper's tuning ranks; the Pareto front")
    if not ranks:
        doc.p("No rise with two or more configurations: no rank and no front.")
    else:
        doc.p("Configurations are ordered by their fraction of falls, then by the metric (mean over replicates); "
              "the front is over (falls fraction, DCM error RMS, ZMP error RMS), all minimised.")
        rows = []
        for e in ranks:
            ranks_text = [f"{e['ranks'][n]['rank']}/{e['ranks'][n]['of']} ({e['ranks'][n]['percentile']:.0f} %)"
                          if n in e["ranks"] else "not run" for n, _ in ERROR_METRICS]
            front = "; ".join(study.describe(k) for k in e["front"][:6]) + (" ..." if len(e["front"]) > 6 else "")
            rows.append([fmt(e["height_m"]), e["configurations"]] + ranks_text + [front])
        doc.table(["rise (m)", "configurations"] + [f"paper's rank: {label} (better than)" for _, label in ERROR_METRICS]
                  + ["Pareto front"], rows)
        pareto = plot_pareto(study, ranks, plots)
        if pareto:
            doc.image(pareto, "DCM against ZMP error RMS of every configuration per rise.")
    summary["ranks"] = [{"height_m": e["height_m"], "configurations": e["configurations"], "ranks": e["ranks"],
                         "paper_on_front": e["paper"] in e["front"], "front": [list(k) for k in e["front"]]}
                        for e in ranks]

    doc.h(2, "Tunings")
    if not tunings:
        doc.p("The database holds no tuning (no `tunings` table): no tuned optimum to mark.")
    for t in tunings:
        doc.p(f"Tuning {t['id']} ({t['experiment']}, {t['algorithm']}, objective {t['objective']}, {t['status']}, "
              f"{t['evaluations']} evaluations): best evaluation {t['best_index']}, objective "
              f"{fmt(t['best_objective']) if t['best_objective'] is not None else '?'}, gains "
              + (", ".join(f"{short(k)} {fmt(v)}" for k, v in sorted(t["best_params"].items())) or "none") + ".")
    summary["tunings"] = tunings

    doc.h(2, "Fig. 4: CoM admittance on against off")
    if fig4 is None:
        doc.p("A_com was not swept: the claim cannot be tested from this database.")
    elif not fig4:
        doc.p("No rise has runs with A_com at the paper's (20, 10) and at (0, 0), other gains at the paper's.")
    else:
        doc.p(f"Difference off - on of each metric (positive: A_com lowers the error), mean and {int(CONFIDENCE * 100)} % "
              "interval over the seed replicates (paired by seed when both sides ran the same seeds).")
        doc.table(["rise (m)", "metric", "off (mm)", "on (mm)", "falls off / on", "off - on, interval", "verdict"],
                  [[fmt(r["height_m"]), r["label"], mm(r["off_mean"]), mm(r["on_mean"]),
                    f"{r['falls_off']}/{r['runs_off']}, {r['falls_on']}/{r['runs_on']}",
                    interval_text(r["interval"]) if r["interval"] else "not enough replicates", r["verdict"]]
                   for r in fig4])
        name = plot_com_admittance(fig4, plots)
        if name:
            doc.image(name, "A_com off minus on per rise, with the interval.")
    summary["com_admittance"] = fig4 or []

    doc.h(2, "The conclusion: CoP admittance against the kp stability limit")
    if boundary is None:
        doc.p("kp and A_cop (cop_x) were not both swept independently: the boundary cannot be measured here.")
    elif not boundary:
        doc.p("No rise has two or more kp and A_cop values with the other gains at the paper's.")
    else:
        for b in boundary:
            doc.p(f"Rise {fmt(b['height_m'])} m: **{b['verdict']}**.")
            doc.table(["A_cop", "kp tested", "stood up to kp", "first fall at kp", "falls/runs", "first falls"],
                      [[fmt(l["a_cop"]), ", ".join(fmt(k) for k in l["kp_tested"]),
                        fmt(l["kp_stable_up_to"]) if l["kp_stable_up_to"] is not None else "none",
                        fmt(l["kp_first_fall"]) if l["kp_first_fall"] is not None else f"none (> {fmt(l['kp_tested'][-1])})",
                        f"{l['falls']}/{l['runs']}", ", ".join(f"run {i}" for i in l["fall_runs"]) or "-"]
                       for l in b["lines"]])
        name = plot_boundary(boundary, plots)
        if name:
            doc.image(name, "Runs in the kp x A_cop plane, the boundary between the last kp that stood and the first that fell.")
    summary["boundary"] = [{"height_m": b["height_m"], "verdict": b["verdict"],
                            "lines": b["lines"]} for b in boundary or []]

    doc.h(2, "The highest step climbed")
    for step in (paper_step, tuned_step):
        if step is None:
            continue
        timing = ", ".join(f"{k} {v}" for k, v in step["timing"].items())
        highest = step["highest_climbed_m"]
        doc.p(f"{step['label'].capitalize()} (timing {timing}): the highest rise where every run climbed is "
              f"**{fmt(highest) + ' m' if highest is not None else 'none'}**"
              + (f"; some run failed at {', '.join(fmt(h) for h in step['failed_m'])} m" if step["failed_m"]
                 else " (the highest tested: the limit is above)") + ". Climbed/runs per rise: "
              + ", ".join(f"{fmt(h)} m {c}/{n}" for h, (c, n) in step["per_height"].items()) + ".")
    if paper_step is None:
        doc.p("No run has the paper's tuning on every design axis.")
    if not tuned_designs:
        doc.p("No tuned gains in the database: the highest step of a tuning cannot be given.")
    summary["highest_step"] = {"paper": paper_step, "tuned": tuned_step}

    doc.h(2, "Notable runs and how to reproduce them")
    notable = []
    if paper_step:
        notable += [[f"the paper's tuning, {fmt(h)} m", rerun(db, i)] for h, i in paper_step["runs"].items()]
    if paper_step:
        for h in paper_step["failed_m"]:
            failing = [r for r in runs if same(r.height(), h) and study.others_at_paper(r, []) and not r.climbed]
            r = min(failing, key=lambda r: r.id)
            what = f"fell ({r.metrics.get('fall_reason') or '?'} at {fmt(r.metric('fall_time_s', 0.0))} s)" if r.fell \
                else f"missed steps ({fmt(r.metric('steps_completed', 0.0))} of {fmt(r.metric('steps_planned', 0.0))})"
            notable.append([f"the paper's tuning failing at {fmt(h)} m: {what}", rerun(db, r.id)])
    for e in ranks:
        standing = [(s["dcm_error_rms_m"], k) for k, s in e["stats"].items()
                    if s["falls"] == 0 and s["dcm_error_rms_m"] is not None]
        if standing:
            best = min(standing)[1]
            run = min(r.id for r in study.configurations(e["height_m"])[best])
            notable.append([f"lowest DCM error standing, {fmt(e['height_m'])} m ({study.describe(best)})", rerun(db, run)])
    for b in boundary or []:
        for l in b["lines"]:
            for i in l["fall_runs"]:
                notable.append([f"first fall on the boundary, {fmt(b['height_m'])} m, A_cop {fmt(l['a_cop'])}, "
                                f"kp {fmt(l['kp_first_fall'])}", rerun(db, i)])
    for r in sorted(tuned_runs, key=lambda r: r.id)[:10]:
        notable.append([f"tuned optimum, {fmt(r.height())} m", rerun(db, r.id)])
    doc.table(["run", "reproduce with"], notable)
    summary["notable"] = notable

    doc.h(2, "What this data cannot say")
    cannot = []
    unswept = [short(k) for k in PAPER_GAIN_KEYS if k not in study.axis_values]
    if unswept:
        cannot.append("Gains never varied (held at the paper's value): " + ", ".join(unswept) + ".")
    if len(sizes) == 1 and sizes[0] == 1:
        cannot.append("No configuration has replicates: every difference is one run against one, with no interval.")
    elif sizes[0] == 1:
        cannot.append(f"{sum(1 for v in replicates.values() if len(v) == 1)} of {len(replicates)} configurations ran "
                      "once: their differences carry no interval.")
    if any(r.get("interval") and r["interval"]["degenerate"] for r in fig4 or []):
        cannot.append("Seed replicates gave identical metrics: the plant has no noise source the seed changes.")
    if len(plants) == 1:
        cannot.append(f"One plant only ({next(iter(plants))[0]}): nothing here about the other plant.")
    if HEIGHT_KEY not in study.axis_values:
        cannot.append(f"One rise only ({fmt(study.heights[0]) if study.heights else '?'} m): nothing about other step heights.")
    fixed_timing = [k for k in TIMING_KEYS[:2] if k not in study.axis_values]
    if fixed_timing:
        cannot.append("The timing was not varied (" + ", ".join(
            f"{short(k)} {fmt(canonical(runs[0].config.get(k, study.defaults.get(k))))}" for k in fixed_timing)
            + "): nothing about faster or slower steps.")
    steps = sorted({fmt(r.config.get("scene.num_steps", "?")) for r in runs})
    cannot.append("Staircase of " + ", ".join(steps) + " steps; results on a longer staircase may differ.")
    for b in boundary or []:
        censored = [fmt(l["a_cop"]) for l in b["lines"] if l["kp_first_fall"] is None]
        if censored:
            cannot.append(f"{fmt(b['height_m'])} m: no fall up to the largest kp tested at A_cop "
                          + ", ".join(censored) + ": the limit there is only bounded from below.")
    if paper_step and paper_step["lowest_failed_m"] is None:
        cannot.append("The paper's tuning climbed every tested rise: its highest climbable step is above "
                      f"{fmt(paper_step['highest_climbed_m'])} m, not measured.")
    if fig4 is None:
        cannot.append("A_com was not swept: Fig. 4 is not tested.")
    if boundary is None:
        cannot.append("kp x A_cop was not swept: the conclusion's boundary is not tested.")
    if maps_left_off:
        cannot.append(f"Only the first {MAX_MAP_PAIRS} pairs of axes have maps; not drawn: "
                      + ", ".join(f"{short(a[0])} x {short(b[0])}" for _, a, b, _ in maps_left_off) + ".")
    if not tunings:
        cannot.append("No tuning in the database: no tuned optimum, and no highest step of tuned gains.")
    doc.items(cannot)
    summary["cannot_say"] = cannot
    summary["plots"] = plots.written
    return doc, summary


def json_default(o):
    if isinstance(o, Run):
        return o.id
    if isinstance(o, tuple):
        return list(o)
    return str(o)


def main():
    parser = argparse.ArgumentParser(prog=PROG, description="Report of a stairlab results database")
    parser.add_argument("--db", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--defaults", required=True, help="JSON {dotted key: default text}")
    args = parser.parse_args()
    try:
        with open(args.defaults, encoding="utf-8") as f:
            defaults = json.load(f)
        out_dir = args.out
        os.makedirs(out_dir, exist_ok=True)
        status_counts, runs, tunings = load(args.db)
        doc, summary = build(args.db, out_dir, status_counts, runs, tunings, defaults)
    except (InputError, OSError, sqlite3.Error, json.JSONDecodeError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    for entry in summary.get("boundary", []):
        for line in entry["lines"]:
            line.pop("cells", None)
    try:
        write_atomically(os.path.join(out_dir, "report.md"), doc.markdown())
        write_atomically(os.path.join(out_dir, "report.html"),
                         doc.html(os.path.join(out_dir, "plots"), f"stairlab report: {args.db}"))
        write_atomically(os.path.join(out_dir, "report.json"),
                         json.dumps(summary, indent=1, sort_keys=True, default=json_default) + "\n")
    except OSError as e:
        print(f"{PROG}: error: {out_dir}: cannot write the report: {e}", file=sys.stderr)
        return 3
    print(f"wrote {os.path.join(out_dir, 'report.md')}, report.html, report.json and {len(summary.get('plots', []))} plots")
    return 0

if __name__ == "__main__":
    sys.exit(main())
