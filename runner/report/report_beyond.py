"""The report's "Beyond the paper" section (issue 22 §5): what the database says past the paper's
experiment, each part only when the runs hold it. (a) The highest rise climbed every step on every
seed, per gain set and gait; (b) one foot per tread against both feet per tread; (c) the push limits
in one line per point (the "Push limits" section has the brackets); (d) the pattern generators.

A gait is (gait.stair_mode, gait.pattern, the plan, the swing apex): the plan is the CoM lift window,
the CoM height and the tread setback (the keys the gait derives above the paper's rise, unless given:
runner/experiment/SceneDerivation.h), "the paper's" when all four are at their defaults; the apex
(gait.swing_height_m) is "the paper's" at its default, else "raised" (derived from the rise, or given).
Runs with a gait-placed push (simulation.plant.push_impulse_ns > 0: push-limit probes) are left out
of (a), (b) and (d), and a stored config run twice counts once. Every value is read from the runs' stored configs and metrics."""

import json

from report_data import PAPER_GAIN_KEYS, canonical, fmt, parse_number, same, short

PUSH_KEY = "simulation.plant.push_impulse_ns"
MODE_KEY = "gait.stair_mode"
PATTERN_KEY = "gait.pattern"
APEX_KEY = "gait.swing_height_m"
SEED_KEY = "simulation.noise_seed"
PLAN_KEYS = ("gait.com_lift_before_s", "gait.com_lift_after_s", "gait.com_height_m", "gait.tread_setback_m")
# The metrics of (b) and (d): (name, label, digits)
COMPARED = (("climb_time_s", "climb_time_s", 3), ("dcm_error_rms_m", "dcm_error_rms_m", 4),
            ("zmp_error_rms_m", "zmp_error_rms_m", 4), ("max_knee_torque_nm", "max_knee_torque_nm", 1))
MAX_FALLS_LISTED = 3


def value(run, key, defaults):
    return canonical(run.config.get(key, run.params.get(key, defaults.get(key))))


def at_default(run, key, defaults):
    d = defaults.get(key)
    return d is not None and same(value(run, key, defaults), canonical(d))


def gains_label(run, defaults):
    """'the paper's' or the gains that differ from it, e.g. 'kp 8, kz 3'."""
    differ = [f"{short(k)} {fmt(value(run, k, defaults))}" for k in PAPER_GAIN_KEYS if not at_default(run, k, defaults)]
    return ", ".join(differ) if differ else "the paper's"


def plan_label(run, defaults):
    differ = [f"{short(k)} {fmt(value(run, k, defaults))}" for k in PLAN_KEYS if not at_default(run, k, defaults)]
    return ("other: " + ", ".join(differ)) if differ else "the paper's"


def apex_label(run, defaults):
    return f"the paper's ({fmt(canonical(defaults.get(APEX_KEY)))} m)" if at_default(run, APEX_KEY, defaults) else "raised"


def gait_of(run, defaults):
    return (str(value(run, MODE_KEY, defaults)), str(value(run, PATTERN_KEY, defaults)), plan_label(run, defaults),
            apex_label(run, defaults))


def unpushed(runs, defaults):
    """The runs without a gait-placed push, each stored config once (two sweeps with different words
    can resolve a point to the same config and each run it: one measurement, not two seeds)."""
    out, seen = [], set()
    for r in runs:
        key = json.dumps(r.config, sort_keys=True)
        if key in seen:
            continue
        seen.add(key)
        v = value(r, PUSH_KEY, defaults)
        if v is None or (isinstance(v, float) and v == 0.0) or v in (0, "0"):
            out.append(r)
    return out


def seed_of(run, defaults):
    v = value(run, SEED_KEY, defaults)
    return int(v) if isinstance(v, float) and v == int(v) else v


def fall_text(run, defaults):
    if run.fell:
        return (f"{fmt(run.height())} m seed {fmt(seed_of(run, defaults))}: fell ({run.metrics.get('fall_reason') or '?'} "
                f"at {fmt(run.metric('fall_time_s', 0.0))} s, {fmt(run.metric('steps_completed', 0.0))}/"
                f"{fmt(run.metric('steps_planned', 0.0))} steps)")
    return (f"{fmt(run.height())} m seed {fmt(seed_of(run, defaults))}: missed steps "
            f"({fmt(run.metric('steps_completed', 0.0))}/{fmt(run.metric('steps_planned', 0.0))})")


def highest_rises(runs, defaults):
    """Per (gains, gait): the rises run, the highest rise up to which every rise climbed every step on
    every run (None when the lowest did not), whether the highest tested was climbed, and the failures."""
    groups = {}
    for r in runs:
        groups.setdefault((gains_label(r, defaults),) + gait_of(r, defaults), []).append(r)
    result = []
    for key, sel in sorted(groups.items()):
        by_rise = {}
        for r in sel:
            by_rise.setdefault(r.height(), []).append(r)
        rises = sorted(by_rise)
        highest, climbed_all = None, True
        for h in rises:
            if not all(r.climbed for r in by_rise[h]):
                climbed_all = False
                break
            highest = h
        failed = sorted((r for r in sel if not r.climbed), key=lambda r: (r.height(), str(seed_of(r, defaults)), r.id))
        result.append({"gains": key[0], "stair_mode": key[1], "pattern": key[2], "plan": key[3], "apex": key[4],
                       "rises_m": rises, "runs": len(sel), "seeds": sorted({str(seed_of(r, defaults)) for r in sel}),
                       "per_rise": {h: [sum(r.climbed for r in by_rise[h]), len(by_rise[h])] for h in rises},
                       "apex_m": {h: sorted({value(r, APEX_KEY, defaults) for r in by_rise[h]}) for h in rises},
                       "highest_climbed_m": highest, "climbed_every_rise": climbed_all,
                       "falls": sum(r.fell for r in sel), "failed": [fall_text(r, defaults) for r in failed],
                       "failed_runs": [r.id for r in failed]})
    return result


def stats(runs, name):
    vals = [r.metric(name) for r in runs if r.metric(name) is not None]
    if name == "climb_time_s":  # 0 when a step was missed: the climbs only
        vals = [r.metric(name) for r in runs if r.climbed and r.metric(name) is not None]
    if not vals:
        return None
    return {"mean": sum(vals) / len(vals), "min": min(vals), "max": max(vals), "n": len(vals)}


def stats_text(s, digits):
    if s is None:
        return "–"
    mean = f"{s['mean']:.{digits}f}"
    lo, hi = f"{s['min']:.{digits}f}", f"{s['max']:.{digits}f}"
    return mean if lo == hi else f"{mean} ({lo}–{hi})"


def compare_by(runs, defaults, axis, context):
    """Rows comparing the values of `axis` (a key) at equal `context` (a function run -> tuple), for
    the contexts where two or more values of the axis ran."""
    cells = {}
    for r in runs:
        cells.setdefault(context(r), {}).setdefault(str(value(r, axis, defaults)), []).append(r)
    rows = []
    for ctx, by_value in sorted(cells.items(), key=lambda kv: str(kv[0])):
        if len(by_value) < 2:
            continue
        for v, sel in sorted(by_value.items()):
            rows.append({"context": ctx, "value": v, "runs": len(sel), "climbed": sum(r.climbed for r in sel),
                         "seeds": sorted({str(seed_of(r, defaults)) for r in sel}),
                         "falls": sum(r.fell for r in sel),
                         "single_support_s": sorted({value(r, "gait.single_support_s", defaults) for r in sel}),
                         "apex_m": sorted({value(r, APEX_KEY, defaults) for r in sel}),
                         "metrics": {name: stats(sel, name) for name, _, _ in COMPARED},
                         "run_ids": [r.id for r in sel]})
    return rows


def push_summary(push_limits):
    """Per point: the smallest limit over its seeds per direction, and the per-seed limits."""
    points = {}
    for r in push_limits:
        points.setdefault((r["experiment"], r["point_hash"]), []).append(r)
    out = []
    for (name, _), rows in points.items():
        first = rows[0]
        directions = {}
        for r in rows:
            directions.setdefault(r["direction"], {})[r["noise_seed"]] = r["survived_ns"]
        out.append({"experiment": name, "overrides": first["overrides"], "max_impulse_ns": first["max_impulse_ns"],
                    "tolerance_ns": first["tolerance_ns"],
                    "directions": {d: {"smallest_ns": min(by_seed.values()),
                                       "per_seed": [[s, by_seed[s]] for s in sorted(by_seed)]}
                                   for d, by_seed in directions.items()}})
    return out


def rise_list(rises):
    return ", ".join(fmt(h) for h in rises)


def beyond_section(runs, push_limits, defaults):
    """(document, {"beyond": ...}): empty when the database holds none of the four parts."""
    from report_document import Document
    doc = Document()
    defaults = {k: parse_number(v) for k, v in defaults.items()}  # paper-tuning.json holds text
    plain = unpushed(runs, defaults)
    parts = {}
    groups = highest_rises(plain, defaults)
    if any(len(g["rises_m"]) >= 2 for g in groups):
        parts["highest_rise"] = groups
    modes = compare_by(plain, defaults, MODE_KEY,
                       lambda r: (r.height(), gains_label(r, defaults), str(value(r, PATTERN_KEY, defaults)),
                                  plan_label(r, defaults)))
    if modes:
        parts["stair_modes"] = modes
    pushes = push_summary(push_limits)
    if pushes:
        parts["push"] = pushes
    patterns = compare_by(plain, defaults, PATTERN_KEY,
                          lambda r: (r.height(), gains_label(r, defaults)) + tuple(
                              x for i, x in enumerate(gait_of(r, defaults)) if i != 1))
    if patterns:
        parts["patterns"] = patterns
    if not parts:
        return doc, {}
    doc.h(2, "Beyond the paper")
    doc.p("Past the paper's experiment, from the runs without a gait-placed push (push-limit probes aside). A gait is "
          "its stair mode, pattern, plan (CoM lift window, CoM height, tread setback: the paper's when all are at their "
          "defaults; above the paper's 0.185 m rise the gait derives other values unless they are given) and swing "
          "apex (the paper's, or raised: derived from the rise or given). A run *climbs* when it did not fall and "
          "completed every planned step; runs of the same stored config count once.")
    if "highest_rise" in parts:
        doc.h(3, "The highest rise climbed, per gain set and gait")
        doc.p("The highest rise up to which every rise run climbed every step on every seed (rises ascending; `>=` "
              "when the highest run was climbed: the limit is above).")
        doc.table(["gains", "stair_mode", "pattern", "plan", "apex", "rises (m)", "seeds", "climbed/runs per rise",
                   "highest rise (m)", "falls", "failures"],
                  [[g["gains"], g["stair_mode"], g["pattern"], g["plan"], g["apex"], rise_list(g["rises_m"]),
                    ", ".join(g["seeds"]), ", ".join(f"{c}/{n}" for c, n in g["per_rise"].values()),
                    ("none" if g["highest_climbed_m"] is None else
                     (">= " if g["climbed_every_rise"] else "") + fmt(g["highest_climbed_m"])),
                    f"{g['falls']}/{g['runs']}",
                    "; ".join(g["failed"][:MAX_FALLS_LISTED]) + (f"; … ({len(g['failed'])} in all)"
                                                                  if len(g["failed"]) > MAX_FALLS_LISTED else "")
                    or "–"] for g in groups])
    if "stair_modes" in parts:
        doc.h(3, "One foot per tread against both feet per tread")
        doc.p("At each rise, gain set, pattern and plan where both stair modes ran: mean over the runs (min–max; "
              "the seeds may differ between the rows); climb_time_s over the climbs only.")
        doc.table(["rise (m)", "gains", "pattern", "plan", "stair_mode", "single_support_s", "apex (m)", "seeds",
                   "climbed/runs", "falls"] + [label for _, label, _ in COMPARED],
                  [[fmt(m["context"][0]), m["context"][1], m["context"][2], m["context"][3], m["value"],
                    ", ".join(fmt(v) for v in m["single_support_s"]), ", ".join(fmt(v) for v in m["apex_m"]),
                    ", ".join(m["seeds"]), f"{m['climbed']}/{m['runs']}", str(m["falls"])]
                   + [stats_text(m["metrics"][name], d) for name, _, d in COMPARED] for m in modes])
    if "push" in parts:
        doc.h(3, "Push robustness")
        doc.p("The smallest push-limit over the seeds per direction (N·s), then each seed's; the brackets, probe "
              "settings and the push's place are in the \"Push limits\" section.")
        directions = list(dict.fromkeys(d for p in pushes for d in p["directions"]))
        doc.table(["point"] + directions,
                  [[f"{p['experiment']}" + (f", `{p['overrides']}`" if p["overrides"] else "")
                    + f" (to {fmt(p['max_impulse_ns'])} N·s by {fmt(p['tolerance_ns'])})"]
                   + [(fmt(p["directions"][d]["smallest_ns"]) + " (" + "/".join(fmt(v) for _, v in
                                                                                p["directions"][d]["per_seed"]) + ")")
                      if d in p["directions"] else "–" for d in directions] for p in pushes])
    if "patterns" in parts:
        doc.h(3, "The pattern generators")
        doc.p("At each rise, gain set and gait (but its pattern) where two or more `gait.pattern` values ran: mean "
              "over the runs (min–max; the seeds may differ between the rows). The highest rise per pattern is the first part's.")
        doc.table(["rise (m)", "gains", "stair_mode", "plan", "apex", "pattern", "seeds", "climbed/runs", "falls"]
                  + [label for _, label, _ in COMPARED],
                  [[fmt(m["context"][0]), m["context"][1], m["context"][2], m["context"][3], m["context"][4],
                    m["value"], ", ".join(m["seeds"]), f"{m['climbed']}/{m['runs']}", str(m["falls"])]
                   + [stats_text(m["metrics"][name], d) for name, _, d in COMPARED] for m in patterns])
        highest = [g for g in groups if len(g["rises_m"]) >= 2]
        by_gait = {}
        for g in highest:
            by_gait.setdefault((g["gains"], g["stair_mode"], g["plan"], g["apex"]), []).append(g)
        lines = []
        for (gains, mode, plan, apex), gs in sorted(by_gait.items()):
            if len(gs) < 2:
                continue
            lines.append(f"gains {gains}, {mode}, plan {plan}, apex {apex}: " + "; ".join(
                f"`{g['pattern']}` " + ("none" if g["highest_climbed_m"] is None else
                                        (">= " if g["climbed_every_rise"] else "") + fmt(g["highest_climbed_m"]) + " m")
                + f" (rises {rise_list(g['rises_m'])})" for g in gs))
        if lines:
            doc.p("Highest rise climbed every step on every seed, per pattern:")
            doc.items(lines)
    return doc, {"beyond": parts}
