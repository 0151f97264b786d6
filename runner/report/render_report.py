#!/usr/bin/python3
"""Writes the report of a stairlab results database: what the runs say about the paper's tuning
and claims (Caron et al., ICRA 2019), as report.md, one self-contained report.html (plots
embedded as data URIs), report.json (the figures, for tools and tests) and plots/*.png + *.svg.

Run by `stairlab report DB --out DIR`, which checks the database and writes DIR/paper-tuning.json
(every config key's default: the paper's values) and DIR/outputs.json (the metrics' names, units and
meanings: `stairlab outputs --json`'s "metrics" list, against which the report's metric roles are
checked and by which a run's metrics are listed). The database is opened read-only.

Definitions used throughout:
- a run is a done row of `runs`; it *stands* when fell = 0 and *climbs* when it also completed
  every planned step (steps_completed = steps_planned);
- axes are the config keys whose value differs between runs; simulation.seed and
  simulation.noise_seed are replicate axes, scene.step_height_m the height axis, every other
  axis a design axis; design axes that always move together (cop_x = cop_y) form one group;
- a configuration is one value of every design axis at one height; its replicates are its runs;
- "the paper's" value of a key is its default (paper-tuning.json);
- the oscillation onset at one A_cop and seed is the first kp (ascending) whose dcm_error_hf_rms_m
  exceeds ONSET_RATIO (1.5) times that of the seed's lowest kp there, or whose run failed (fell or
  missed a step): report_analysis.oscillation_onset;
- a push limit is the largest impulse of simulation.plant.push_impulse_ns a point survived by
  bisection (table push_limits, `stairlab push-limit`), per direction and noise seed;
- "Beyond the paper" (report_beyond.py): the highest rise per gain set and gait, the stair modes,
  the push limits per point and the pattern generators, each part only when the runs hold it.

Usage: render_report.py --db DB --out DIR --defaults FILE --outputs FILE
Exit status: 0 on success, 2 on bad input.
"""

import argparse
import json
import os
import sqlite3
import sys

sys.dont_write_bytecode = True  # no __pycache__ beside the sources of the checkout

from report_analysis import (ERROR_METRICS, HF_METRIC, ONSET_RATIO, TIMING_KEYS, com_admittance, highest_step,
                             rank_and_front, stability_boundary, use_outputs)
from report_beyond import beyond_section
from report_data import (HEIGHT_KEY, PAPER_GAIN_KEYS, InputError, Outputs, Run, Study, canonical, fmt, load,
                         load_push_limits, mm, same, short)
from report_document import Document, write_atomically
from report_plots import (MAX_MAP_PAIRS, Plots, plot_boundary, plot_com_admittance, plot_pareto, plot_success_maps,
                          plot_tracking)
from report_statistics import CONFIDENCE

PROG = "render_report.py"


def rerun(db, run_id):
    return f"`stairlab rerun {db} {run_id}`"


def interval_text(ci, scale=1000.0, unit="mm"):
    return (f"{ci['mean_difference'] * scale:+.2f} {unit} [{ci['ci_low'] * scale:+.2f}, {ci['ci_high'] * scale:+.2f}]"
            f" ({ci['method']})")


def plant_counts(runs):
    """Runs per (plant model, physics rate, control period), read from the stored configs."""
    plants = {}
    for r in runs:
        key = (str(r.config.get("simulation.plant.model", "ideal")), fmt(r.config.get("scene.physics_rate_hz", "?")),
               fmt(r.config.get("simulation.control_period_s", "?")))
        plants[key] = plants.get(key, 0) + 1
    return plants


def configurations_of(study, runs):
    """The runs of each configuration: {(rise, design key): [runs]}."""
    replicates = {}
    for r in runs:
        replicates.setdefault((r.height(), study.design_key(r)), []).append(r)
    return replicates


def tuned_of(study, runs, tunings):
    """The design keys and runs that match a tuning's best gains."""
    tuned_designs, tuned_runs = set(), []
    for t in tunings:
        if t["best_params"]:
            match = [r for r in runs if all(same(canonical(study.value(r, k)), canonical(v))
                                            for k, v in t["best_params"].items())]
            tuned_runs += match
            tuned_designs |= {study.design_key(r) for r in match}
    return tuned_designs, tuned_runs


# Each section below returns (its part of the document, its entries of report.json).

def introduction(db, status_counts, runs, plants, all_experiments, chosen):
    doc = Document()
    doc.h(1, f"stairlab report: `{db}`")
    counts = ", ".join(f"{n} {s}" for s, n in sorted(status_counts.items())) or "no runs"
    experiments = sorted({r.experiment for r in runs})
    if chosen:
        doc.p(f"Runs of experiment `{chosen}`: {counts} (the database holds {', '.join(all_experiments)}).")
    else:
        doc.p(f"Runs in the database: {counts}. Experiments: {', '.join(experiments) or 'none'}.")
        if len(experiments) > 1:
            doc.p(f"The database holds {len(experiments)} experiments; this report treats their runs as one study. "
                  f"`stairlab report {db} --experiment NAME` reports one of them.")
    if plants:
        doc.p("Plant: " + "; ".join(f"**{k[0]}** at {k[1]} Hz physics, control period {k[2]} s ({n} runs)"
                                     for k, n in sorted(plants.items())) + " (read from the stored configs).")
    return doc, {"experiment": chosen,
                 "plants": [{"plant": k[0], "physics_rate_hz": k[1], "control_period_s": k[2], "runs": n}
                            for k, n in sorted(plants.items())]}


def no_runs_section():
    doc = Document()
    doc.p("The database holds no finished run: there is nothing to report. Run a sweep into it first, "
          "e.g. `scripts/paper-claims.sh`.")
    return doc, {}


def single_run_section(db, r, outputs):
    doc = Document()
    doc.p("The database holds one finished run: there is nothing to compare it with, so no map, rank, "
          "front, interval or boundary can be given. Its metrics:")
    listed = [k for k in outputs.names() if k in r.metrics]
    unlisted = sorted(k for k in r.metrics if k not in outputs.metrics)  # a database of another version
    doc.table(["metric", "value", "unit"], [[k, fmt(r.metrics[k]), outputs.unit(k)] for k in listed]
              + [[k, fmt(r.metrics[k]), "?"] for k in unlisted])
    doc.p(f"Reproduce it: {rerun(db, r.id)}.")
    return doc, {"single_run": r.id}


def headline_section(paper_step, tuned_step, fig4, boundary, ranks):
    doc = Document()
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
    return doc, {"headline": headline}


def axes_section(study, runs, replicates):
    doc = Document()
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
    sizes = sorted({len(v) for v in replicates.values()})
    doc.p(f"{len(replicates)} configurations (design point x rise), {len(runs)} runs; replicates per configuration: "
          + ", ".join(str(s) for s in sizes) + ".")
    return doc, {"axes": {k: v for k, v in study.axis_values.items()}, "groups": study.groups}


def success_maps_section(study, maps):
    """`maps`: plot_success_maps's list, the pairs left off (name None) included."""
    doc = Document()
    doc.h(2, "Success maps")
    drawn = [m for m in maps if m[0] is not None]
    if not drawn:
        doc.p("No pair of design axes with two or more values each (other axes at the paper's values): no map.")
    for name, ga, gb, _ in drawn:
        doc.image(name, f"Runs that stood (fell = 0) over {study.group_label(ga)} x {study.group_label(gb)}, per rise, "
                        "other axes at the paper's values; the star is the paper's tuning.")
    return doc, {}


def tracking_section(study, plots):
    doc = Document()
    doc.h(2, "Tracking errors against each swept gain")
    tracking = plot_tracking(study, plots)
    if not tracking:
        doc.p("No design axis with two or more values (others at the paper's): no curve.")
    for name, g, labels in tracking:
        doc.image(name, f"{', '.join(labels)} against {study.group_label(g)}, per rise, other axes at the paper's values.")
    return doc, {}


def ranks_section(study, ranks, plots):
    doc = Document()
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
    return doc, {"ranks": [{"height_m": e["height_m"], "configurations": e["configurations"], "ranks": e["ranks"],
                            "paper_on_front": e["paper"] in e["front"], "front": [list(k) for k in e["front"]]}
                           for e in ranks]}


def tunings_section(tunings):
    doc = Document()
    doc.h(2, "Tunings")
    if not tunings:
        doc.p("The database holds no tuning (no `tunings` table): no tuned optimum to mark.")
    for t in tunings:
        doc.p(f"Tuning {t['id']} ({t['experiment']}, {t['algorithm']}, objective {t['objective']}, {t['status']}, "
              f"{t['evaluations']} evaluations): best evaluation {t['best_index']}, objective "
              f"{fmt(t['best_objective']) if t['best_objective'] is not None else '?'}, gains "
              + (", ".join(f"{short(k)} {fmt(v)}" for k, v in sorted(t["best_params"].items())) or "none") + ".")
    return doc, {"tunings": tunings}


def push_limits_section(push_limits):
    """The largest impulse survived per point, direction and noise seed (table push_limits)."""
    doc = Document()
    if not push_limits:
        return doc, {}
    doc.h(2, "Push limits")
    points = {}
    for r in push_limits:
        points.setdefault((r["experiment"], r["point_hash"]), []).append(r)
    doc.p("The largest push impulse survived (no fall to the run's end), found by bisection over "
          "`simulation.plant.push_impulse_ns` with one run per probe (`stairlab push-limit`, or the push objective of "
          "`stairlab tune`); the smallest impulse that fell in brackets, `>=` when the largest probed was survived. "
          "Directions in W: forward is up the stairs, left is +y.")
    summary = []
    for (name, _), rows in points.items():
        first = rows[0]
        seeds = sorted({r["noise_seed"] for r in rows})
        directions = list(dict.fromkeys(r["direction"] for r in rows))
        doc.p(f"{name}, {('`' + first['overrides'] + '`') if first['overrides'] else 'the file’s values'}: push at "
              f"phase {fmt(first['push_phase'])} of the first single support on tread {first['push_tread']}, "
              f"{fmt(first['push_duration_s'])} s; impulse in [0, {fmt(first['max_impulse_ns'])}] N·s to "
              f"{fmt(first['tolerance_ns'])} N·s.")
        table = []
        for d in directions:
            cells, limits = [], []
            for seed in seeds:
                r = next((x for x in rows if x["direction"] == d and x["noise_seed"] == seed), None)
                if r is None:
                    cells.append("–")
                    continue
                limits.append(r["survived_ns"])
                if r["fell_ns"] is None:
                    cells.append(f">= {fmt(r['survived_ns'])}")
                elif r["fell_ns"] == 0:
                    cells.append("fell unpushed")
                else:
                    cells.append(f"{fmt(r['survived_ns'])} ({fmt(r['fell_ns'])})")
            table.append([d] + cells + [fmt(min(limits)) if limits else "–"])
        doc.table(["direction"] + [f"noise seed {s} [N·s]" for s in seeds] + ["smallest [N·s]"], table)
        summary.append({"experiment": name, "overrides": first["overrides"], "rows": rows})
    return doc, {"push_limits": summary}


def com_admittance_section(fig4, plots):
    doc = Document()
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
    return doc, {"com_admittance": fig4 or []}


def boundary_section(boundary, plots):
    doc = Document()
    doc.h(2, "The conclusion: CoP admittance against the kp stability limit")
    if boundary is None:
        doc.p("kp and A_cop (cop_x) were not both swept independently: the boundary cannot be measured here.")
    elif not boundary:
        doc.p("No rise has two or more kp and A_cop values with the other gains at the paper's.")
    else:
        doc.p(f"Oscillation onset, per A_cop and seed: the first kp (ascending) whose {HF_METRIC[0]} "
              f"({HF_METRIC[1]}, over the walking part) exceeds {fmt(ONSET_RATIO)} times that of the lowest kp run at "
              "the same A_cop and seed (*oscillates*), or whose run failed: fell or missed a step (*fails*).")
        for b in boundary:
            doc.p(f"Rise {fmt(b['height_m'])} m: **{b['verdict']}**.")
            doc.items(l["onset_text"] for l in b["lines"])
            doc.table(["A_cop", "kp tested", "stood up to kp", "first fall at kp", "falls/runs", "first falls",
                       f"{HF_METRIC[1]} (mm) by kp, mean over seeds"],
                      [[fmt(l["a_cop"]), ", ".join(fmt(k) for k in l["kp_tested"]),
                        fmt(l["kp_stable_up_to"]) if l["kp_stable_up_to"] is not None else "none",
                        fmt(l["kp_first_fall"]) if l["kp_first_fall"] is not None else f"none (> {fmt(l['kp_tested'][-1])})",
                        f"{l['falls']}/{l['runs']}", ", ".join(f"run {i}" for i in l["fall_runs"]) or "-",
                        ", ".join(mm(v) if v is not None else "-" for v in l["hf_by_kp"])]
                       for l in b["lines"]])
        name = plot_boundary(boundary, plots)
        if name:
            doc.image(name, "Runs in the kp x A_cop plane, the boundary between the last kp that stood and the first that fell.")
    return doc, {"boundary": [{"height_m": b["height_m"], "verdict": b["verdict"],
                               "lines": b["lines"]} for b in boundary or []]}


def highest_step_section(paper_step, tuned_step, tuned_designs):
    doc = Document()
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
    return doc, {"highest_step": {"paper": paper_step, "tuned": tuned_step}}


def notable_runs_section(db, study, runs, paper_step, ranks, boundary, tuned_runs):
    doc = Document()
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
    return doc, {"notable": notable}


def cannot_say_section(study, runs, replicates, plants, fig4, boundary, paper_step, maps, tunings):
    doc = Document()
    doc.h(2, "What this data cannot say")
    cannot = []
    sizes = sorted({len(v) for v in replicates.values()})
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
    maps_left_off = [m for m in maps if m[0] is None]
    if maps_left_off:
        cannot.append(f"Only the first {MAX_MAP_PAIRS} pairs of axes have maps; not drawn: "
                      + ", ".join(f"{short(a[0])} x {short(b[0])}" for _, a, b, _ in maps_left_off) + ".")
    if not tunings:
        cannot.append("No tuning in the database: no tuned optimum, and no highest step of tuned gains.")
    doc.items(cannot)
    return doc, {"cannot_say": cannot}


def build(db, out_dir, status_counts, runs, tunings, defaults, outputs, all_experiments=(), chosen=None, push_limits=()):
    """The report's document and its report.json summary: the sections in order."""
    doc = Document()
    summary = {"database": db, "status_counts": status_counts, "done_runs": len(runs)}

    def add(section):
        part, fields = section
        doc.add(part)
        summary.update(fields)

    plants = plant_counts(runs)
    add(introduction(db, status_counts, runs, plants, all_experiments, chosen))
    if not runs:
        add(no_runs_section())
        return doc, summary
    if len(runs) == 1:
        add(single_run_section(db, runs[0], outputs))
        add(push_limits_section(push_limits))
        return doc, summary

    study = Study(runs, defaults)
    plots = Plots(out_dir)
    tuned_designs, tuned_runs = tuned_of(study, runs, tunings)
    ranks = rank_and_front(study, tuned_designs)
    fig4 = com_admittance(study)
    boundary = stability_boundary(study)
    paper_step = highest_step(study, lambda r: study.others_at_paper(r, []), "the paper's tuning")
    tuned_step = (highest_step(study, lambda r: study.design_key(r) in tuned_designs, "the tuned gains")
                  if tuned_designs else None)
    replicates = configurations_of(study, runs)

    add(headline_section(paper_step, tuned_step, fig4, boundary, ranks))
    add(axes_section(study, runs, replicates))
    maps = plot_success_maps(study, plots)
    add(success_maps_section(study, maps))
    add(tracking_section(study, plots))
    add(ranks_section(study, ranks, plots))
    add(tunings_section(tunings))
    add(push_limits_section(push_limits))
    add(beyond_section(runs, push_limits, defaults))
    add(com_admittance_section(fig4, plots))
    add(boundary_section(boundary, plots))
    add(highest_step_section(paper_step, tuned_step, tuned_designs))
    add(notable_runs_section(db, study, runs, paper_step, ranks, boundary, tuned_runs))
    add(cannot_say_section(study, runs, replicates, plants, fig4, boundary, paper_step, maps, tunings))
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
    parser.add_argument("--outputs", required=True, help="JSON of `stairlab outputs --json` (its \"metrics\" list)")
    parser.add_argument("--experiment", help="report only this experiment's runs")
    args = parser.parse_args()
    try:
        with open(args.defaults, encoding="utf-8") as f:
            defaults = json.load(f)
        outputs = Outputs(args.outputs)
        use_outputs(outputs)
        out_dir = args.out
        os.makedirs(out_dir, exist_ok=True)
        status_counts, runs, tunings, experiments = load(args.db, args.experiment)
        push_limits = load_push_limits(args.db, args.experiment)
        doc, summary = build(args.db, out_dir, status_counts, runs, tunings, defaults, outputs, experiments,
                             args.experiment, push_limits)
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
