"""What the report computes from a study: per-configuration summaries, the paper's rank and the
Pareto front, the Fig. 4 comparison, the kp x A_cop boundary with its oscillation onset and the highest
rise climbed."""

import math

from report_data import canonical, fmt, same, short
from report_statistics import difference_interval, mean, pareto_front

KP_KEY = "stabilizer.dcm.kp"
COP_KEY = "stabilizer.admittance.cop_x"
COM_KEYS = ("stabilizer.admittance.com_x", "stabilizer.admittance.com_y")
TIMING_KEYS = ("gait.single_support_s", "gait.double_support_s", "gait.swing_height_m")
# The metrics the report's claims and plots rest on, by role, with the words its text gives them.
# use_outputs checks each against `stairlab outputs --json` before anything is computed (a renamed
# metric stops the report in one line instead of emptying its tables); all are in metres, shown in mm.
ERROR_METRICS = (("dcm_error_rms_m", "DCM error RMS"), ("zmp_error_rms_m", "ZMP error RMS"))
# The DCM error's part above ~2 Hz (ClosedLoopMetrics.h): the oscillation that high kp brings.
HF_METRIC = ("dcm_error_hf_rms_m", "DCM error RMS above ~2 Hz")
# The tracking metrics the report plots against each gain: the claims' two and the oscillation.
TRACKING_METRICS = ERROR_METRICS + (HF_METRIC,)
# The oscillation onset: a kp whose HF_METRIC exceeds this many times the lowest kp's.
ONSET_RATIO = 1.5


def use_outputs(outputs):
    """Checks the role metrics against the outputs list (report_data.Outputs): each a metric in m."""
    for name, _ in TRACKING_METRICS:
        outputs.require(name, "m")


def summarize(runs):
    out = {"runs": len(runs), "falls": sum(r.fell for r in runs), "climbed": sum(r.climbed for r in runs)}
    for name, _ in TRACKING_METRICS:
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


def oscillation_onset(runs_by_kp):
    """The oscillation onset on each seed of one A_cop value, from {kp: [runs]}: the first kp
    (ascending) where a run failed (fell or missed a step) or where HF_METRIC exceeds ONSET_RATIO
    times its mean over that seed's runs at the seed's lowest kp. Returns the seeds grouped by
    onset, in kp order (None, no onset, last): [{"kp_onset", "seeds", "failed_seeds",
    "oscillating_seeds", "kp_lowest", "kp_highest"}], and whether some seed lacked the metric at
    its lowest kp (then only failures count on it)."""
    name = HF_METRIC[0]
    by_seed = {}
    for k in sorted(runs_by_kp):
        for r in runs_by_kp[k]:
            by_seed.setdefault(r.seed, {}).setdefault(k, []).append(r)
    onsets, missing = {}, False
    for seed, cells in sorted(by_seed.items()):
        kps = sorted(cells)
        base_values = [r.metric(name) for r in cells[kps[0]] if r.metric(name) is not None]
        base = mean(base_values) if base_values else None
        missing = missing or not base
        onset = None
        for k in kps:
            if any(not r.climbed for r in cells[k]):
                onset = (k, "failed")
                break
            if base and any(r.metric(name) is not None and r.metric(name) > ONSET_RATIO * base for r in cells[k]):
                onset = (k, "oscillating")
                break
        key = onset[0] if onset else None
        group = onsets.setdefault(key, {"kp_onset": key, "seeds": [], "failed_seeds": [], "oscillating_seeds": [],
                                        "kp_lowest": kps[0], "kp_highest": kps[-1]})
        group["seeds"].append(seed)
        if onset:
            group[onset[1] + "_seeds"].append(seed)
        group["kp_lowest"] = min(group["kp_lowest"], kps[0])
        group["kp_highest"] = max(group["kp_highest"], kps[-1])
    groups = sorted(onsets.values(), key=lambda g: (g["kp_onset"] is None, g["kp_onset"] or 0.0))
    return groups, missing


def seeds_text(seeds):
    return ("seed " if len(seeds) == 1 else "seeds ") + ", ".join(str(s) for s in seeds)


def onset_text(a_cop, groups, missing):
    """"A_cop 0.01: onset kp 20 on seeds 0, 1, 2" (seeds that agree on one kp together)."""
    parts = []
    for i, g in enumerate(groups):
        if g["kp_onset"] is None:
            text = f"no onset up to kp {fmt(g['kp_highest'])} on {seeds_text(g['seeds'])}"
        else:
            text = f"{'onset ' if i == 0 else ''}kp {fmt(g['kp_onset'])} on {seeds_text(g['seeds'])}"
            why = []
            if g["oscillating_seeds"]:
                why.append("oscillates" if len(g["oscillating_seeds"]) == len(g["seeds"]) else
                           f"oscillates on {seeds_text(g['oscillating_seeds'])}")
            if g["failed_seeds"]:
                why.append("fails" if len(g["failed_seeds"]) == len(g["seeds"]) else
                           f"fails on {seeds_text(g['failed_seeds'])}")
            text += f" ({', '.join(why)})"
        parts.append(text)
    note = f" (no positive {HF_METRIC[0]} at the lowest kp of some seed: failures only there)" if missing else ""
    return f"A_cop {fmt(a_cop)}: " + "; ".join(parts) + note


def stability_boundary(study):
    """Per height and A_cop value: the highest kp below which every run stood, the first kp with a
    fall, and the oscillation onset per seed (oscillation_onset), other axes at the paper's values."""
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
            onset, missing = oscillation_onset({k: cells[(c, k)] for k in tested})
            lines.append({"a_cop": c, "kp_tested": tested, "kp_stable_up_to": stable[-1] if stable else None,
                          "kp_first_fall": first_fall, "fall_runs": fall_runs,
                          "falls": sum(r.fell for k in tested for r in cells[(c, k)]),
                          "runs": sum(len(cells[(c, k)]) for k in tested),
                          "onset": onset, "onset_text": onset_text(c, onset, missing),
                          "hf_by_kp": [summarize(cells[(c, k)])[HF_METRIC[0]] for k in tested]})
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
