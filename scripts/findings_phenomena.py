"""docs/findings/phenomena.md: "Does the simulation behave like HRP-4?" (issue 9 §3), five rows on
the ideal, realistic and rigid plants, each computed from its databases:

1. kp x A_cop on the two-step staircase (experiments/phenomena-kp-threshold.yaml), per noise seed:
   per A_cop the onset kp is the first kp whose DCM-error high-frequency rms exceeds HF_RATIO x the
   lowest kp's, or that fails (fell, or steps_completed < steps_planned). The rms is the results
   view's `dcm_error_hf_rms_m` when every run has it, else scripts/phenomena_trace.py's `osc`
   measure of the run's trace (DCM error over the walk minus its 0.5 s centred moving average,
   rms of its norm); the spectrum peak likewise (`dcm_error_peak_hz`, or `osc`'s peak of the
   sagittal (x) DCM error in 1-25 Hz, where the README's kp oscillation showed).
2. A_cop 0.01 -> 0.02 at kp 5, from the same sweep: DCM error, ZMP error (z_m - z_qp) and ZMP
   offset (z_qp - z_d) rms per seed.
3. Fig. 4 (experiments/paper-fig4-com-admittance.yaml): A_com (0, 0) against (20, 10), both
   errors, and the heel tilt of each single support (phenomena_trace.py `tilt`).
4. The standing push (experiments/phenomena-standing-push.yaml as it is), DCM gains (1, 10)
   against (2, 5), with and without its pushes: phenomena_trace.py `push`.
5. The climb (experiments/paper-airbus-staircase.yaml), noise seed 0.

The figures the rows compare against are the documented ones (HRP-4, Choreonoid, the paper), kept
below as named constants; everything else is read from the runs.
"""

import os

import findings_common as fc
from findings_common import Document, fmt, pct, span, verdict_cell

KP_FILE = "experiments/phenomena-kp-threshold.yaml"
FIG4_FILE = "experiments/paper-fig4-com-admittance.yaml"
PUSH_FILE = "experiments/phenomena-standing-push.yaml"
CLIMB_FILE = "experiments/paper-airbus-staircase.yaml"
PLANT_ORDER = ("ideal", "realistic", "rigid")

HF_COLUMN, PEAK_COLUMN = "dcm_error_hf_rms_m", "dcm_error_peak_hz"
HF_RATIO = 1.5               # onset: high-frequency DCM error above this multiple of the lowest kp's
HRP4_KP_ONSET = 30.0         # documented on HRP-4: oscillates or falls at or below kp 30 ...
HRP4_A_COP = 0.01            # ... with A_cop 0.01
ROW2_KP, ROW2_A_COP = 5.0, (0.01, 0.02)   # documented: A_cop 0.01 -> 0.02 at the paper's kp 5
PUSH_GAINS = ((1.0, 10.0), (2.0, 5.0))    # Choreonoid: (P 1, I 10) underdamped, (P 2, I 5) better
PAPER_CLIMB_TIME_S = (16.0, 20.0)         # the paper's climb of the Airbus staircase: 16-20 s

KP, KI = "stabilizer.dcm.kp", "stabilizer.dcm.ki"
COP_X, COM_X, COM_Y = "stabilizer.admittance.cop_x", "stabilizer.admittance.com_x", "stabilizer.admittance.com_y"
FIRST_FOOT = "gait.first_swing_foot"
PUSH_FORCES = ["simulation.plant.pushes.0.force_x_n", "simulation.plant.pushes.0.force_y_n",
               "simulation.plant.pushes.0.force_z_n"]
DOCUMENTED = {
    1: "high kp oscillates or falls, at or below kp = 30 with A_cop 0.01; lower threshold at larger A_cop",
    2: "A_cop 0.01 → 0.02: measured ZMP closer to z_qp, DCM tracking worse",
    3: "Fig. 4: without A_com the robot tilts back on its heel in left-foot support; A_com (20, 10) improves DCM and ZMP tracking",
    4: "standing push: (P 1, I 10) underdamped return, (P 2, I 5) better",
    5: "the paper's tuning climbs the Airbus staircase (5 × 0.185 m, SS 1.4 s, DS 0.2 s) without a fall, climb time 16–20 s",
}
SHORT = {1: "high kp oscillates or falls; earlier at larger A_cop", 2: "A_cop 0.01 → 0.02: ZMP closer, DCM worse",
         3: "Fig. 4: A_com improves tracking; heel tilt without it", 4: "standing push: (1, 10) underdamped, (2, 5) better",
         5: "the paper's tuning climbs the Airbus staircase"}


class Plan:
    """The sweeps of one engine and plant, and their databases."""

    def __init__(self, ctx, engine, plant):
        self.ctx, self.engine, self.plant = ctx, engine, plant
        self.base = fc.PLANTS[plant] + [f"scene.engine={engine}"]
        name = f"{engine}-{plant}"
        self.kp_db, self.fig4_db = ctx.db(f"phenomena-kp-{name}"), ctx.db(f"phenomena-fig4-{name}")
        self.push_db, self.climb_db = ctx.db(f"phenomena-push-{name}"), ctx.db(f"phenomena-climb-{name}")
        if ctx.smoke:
            self.seeds, self.feet = [0], ["right"]
            short = ["scene.num_steps=1", "simulation.duration_s=0"]
            self.kp_words = ["sweep.mode=zip", "stabilizer.dcm.kp=5,45,5", "stabilizer.admittance.cop_x=0.01,0.01,0.02",
                             "stabilizer.admittance.cop_y=0.01,0.01,0.02"] + short
            self.fig4_words, self.push_words, self.climb_words = [], ["simulation.duration_s=3"], short
        else:
            self.seeds, self.feet = [0, 1, 2], ["right", "left"]
            self.kp_words, self.fig4_words, self.push_words, self.climb_words = [], [], [], []

    def commands(self):
        """{part: [(argv, db)]}."""
        c, s = self.ctx, self.ctx.sweep
        gains = ["sweep.mode=zip", f"{KP}=" + ",".join(fc.fmt_value(p) for p, _ in PUSH_GAINS),
                 f"{KI}=" + ",".join(fc.fmt_value(i) for _, i in PUSH_GAINS)]
        unpushed = [f"{k}=0" for k in PUSH_FORCES]
        return {
            "kp": [(s(KP_FILE, self.base + [f"{fc.NOISE_SEED_KEY}={n}"] + self.kp_words, self.kp_db), self.kp_db)
                   for n in self.seeds],
            "fig4": [(s(FIG4_FILE, self.base + [f"{fc.NOISE_SEED_KEY}={n}", f"{FIRST_FOOT}={f}"] + self.fig4_words,
                        self.fig4_db), self.fig4_db) for f in self.feet for n in self.seeds],
            "push": [(s(PUSH_FILE, self.base + gains + self.push_words, self.push_db), self.push_db),
                     (s(PUSH_FILE, self.base + gains + unpushed + self.push_words, self.push_db), self.push_db)],
            "climb": [(s(CLIMB_FILE, self.base + [f"{fc.NOISE_SEED_KEY}=0"] + self.climb_words, self.climb_db),
                       self.climb_db)],
        }

    def sweep_tasks(self):
        tasks = []
        for part, cmds in self.commands().items():
            for i, (argv, db) in enumerate(cmds):
                tasks.append(fc.Task(f"{self.engine} {self.plant} {part} sweep {i + 1}/{len(cmds)}", argv,
                                     self.ctx.path("logs", f"{os.path.basename(db)[:-3]}-{i}.log")))
        return tasks

    def trace_tasks(self):
        import phenomena_trace as pt
        c = self.ctx
        tasks = []
        kp_runs = fc.select(fc.read_runs(self.kp_db), self.base)
        if not uses_column(kp_runs):
            tasks += fc.trace_tasks(c, self.kp_db, kp_runs, "osc", lambda cols, r: pt.osc_measures(cols))
        tasks += fc.trace_tasks(c, self.fig4_db, fc.select(fc.read_runs(self.fig4_db), self.base), "tilt",
                                lambda cols, r: {"supports": pt.tilt_measures(cols)})
        pushed = [r for r in fc.select(fc.read_runs(self.push_db), self.base) if is_pushed(r)]
        tasks += fc.trace_tasks(c, self.push_db, pushed, "push", lambda cols, r: pt.push_measures(
            cols, float(r.get("simulation.plant.pushes.0.time_s")), float(r.get("simulation.plant.pushes.0.duration_s"))))
        return tasks


def plans(ctx, engine="bullet"):
    return [Plan(ctx, engine, p) for p in PLANT_ORDER]


def is_pushed(r):
    return any(abs(float(r.get(k) or 0.0)) > 0.0 for k in PUSH_FORCES)


def uses_column(runs):
    return bool(runs) and all(r.metric(HF_COLUMN) is not None for r in runs)


def key_of(r, key):
    v = r.get(key)
    try:
        return float(v)
    except (TypeError, ValueError):
        return v


# --- row 1 and 2: kp x A_cop ---------------------------------------------------------------------

def kp_analysis(ctx, plan):
    runs = fc.read_runs(plan.kp_db)
    sel = fc.select(runs, plan.base)
    column = uses_column(sel)

    def hf(r):
        if column:
            return r.metric(HF_COLUMN), r.metric(PEAK_COLUMN)
        m = fc.measures(ctx, r, "osc")
        return (m["hf_rms_m"], m["peak_x_hz"]) if m else (None, None)

    cells = {}
    for r in sel:
        cells.setdefault((key_of(r, COP_X), key_of(r, fc.NOISE_SEED_KEY)), []).append(r)
    out = {"runs": runs or [], "selected": sel, "source": "column" if column else "trace",
           "cops": sorted({k[0] for k in cells}), "seeds": sorted({k[1] for k in cells}),
           "kps": sorted({key_of(r, KP) for r in sel}), "cells": {}}
    for key, rs in cells.items():
        rs.sort(key=lambda r: key_of(r, KP))
        by_kp = {key_of(r, KP): (r,) + hf(r) for r in rs}
        lowest = by_kp[min(by_kp)][1]
        onset, why = None, ""
        for kp, (r, h, _) in sorted(by_kp.items()):
            if r.failed:
                onset, why = kp, "fell" if r.fell else "missed a step"
                break
            if h is not None and lowest and h > HF_RATIO * lowest:
                onset, why = kp, f"hf × {h / lowest:.2f}"
                break
        out["cells"][key] = {"by_kp": by_kp, "lowest_hf": lowest, "onset": onset, "why": why}
    return out


def onset_value(k, cop, seed):
    cell = k["cells"].get((cop, seed))
    return None if cell is None else cell["onset"]


def onsets_text(k, cop):
    groups = {}
    for s in k["seeds"]:
        if (cop, s) in k["cells"]:
            o = onset_value(k, cop, s)
            groups.setdefault(o, []).append(s)
    top = fc.fmt_value(max(k["kps"])) if k["kps"] else "?"
    return "; ".join((f"kp {fc.fmt_value(o)}" if o is not None else f"none up to kp {top}") + f" ({fc.seeds_text(ss)})"
                     for o, ss in sorted(groups.items(), key=lambda g: (g[0] is None, g[0] or 0)))


def row1(k):
    if not k["cells"]:
        return None
    inf = float("inf")
    thr = [s for s in k["seeds"] if (onset_value(k, HRP4_A_COP, s) or inf) <= HRP4_KP_ONSET]
    ordered = []
    if len(k["cops"]) >= 2:
        for s in k["seeds"]:
            o = [onset_value(k, c, s) or inf for c in k["cops"] if (c, s) in k["cells"]]
            if len(o) >= 2 and all(a >= b for a, b in zip(o, o[1:])) and o[-1] < o[0]:
                ordered.append(s)
    n = len(k["seeds"])
    if HRP4_A_COP not in k["cops"]:
        verdict = "untested"
    elif len(thr) == n and len(ordered) == n:
        verdict = "reproduced"
    elif thr or ordered:
        verdict = "partly"
    else:
        verdict = "no"
    onset = (f"onset at A_cop {fc.fmt_value(HRP4_A_COP)}: {onsets_text(k, HRP4_A_COP)}" if HRP4_A_COP in k["cops"]
             else f"A_cop {fc.fmt_value(HRP4_A_COP)} not run")
    order = f"earlier at larger A_cop on {len(ordered)} of {n} seeds"
    detail = "; ".join([onset] + [f"A_cop {fc.fmt_value(c)}: {onsets_text(k, c)}" for c in k["cops"] if c != HRP4_A_COP]
                       + [order])
    return {"verdict": verdict, "key": f"{onset}; {order}", "detail": detail, "threshold_seeds": thr,
            "ordered_seeds": ordered}


def row2(k):
    pairs = []
    for s in k["seeds"]:
        cells = [k["cells"].get((c, s)) for c in ROW2_A_COP]
        if all(c and ROW2_KP in c["by_kp"] for c in cells):
            lo, hi = (c["by_kp"][ROW2_KP][0] for c in cells)
            pairs.append((s, lo, hi))
    if not pairs:
        return None
    closer = [s for s, lo, hi in pairs if hi.metric("zmp_error_rms_m") < lo.metric("zmp_error_rms_m")]
    worse = [s for s, lo, hi in pairs if hi.metric("dcm_error_rms_m") > lo.metric("dcm_error_rms_m")]
    n = len(pairs)
    verdict = "reproduced" if len(closer) == n and len(worse) == n else "partly" if closer or worse else "no"

    def change(name):
        return span_pct([(lo.metric(name), hi.metric(name)) for _, lo, hi in pairs])

    key = f"ZMP error {change('zmp_error_rms_m')}, DCM error {change('dcm_error_rms_m')} ({fc.seeds_text([p[0] for p in pairs])})"
    detail = key + "; " + "; ".join(
        f"seed {fc.fmt_value(s)}: ZMP {fmt(lo.metric('zmp_error_rms_m'))} → {fmt(hi.metric('zmp_error_rms_m'))} m, "
        f"DCM {fmt(lo.metric('dcm_error_rms_m'))} → {fmt(hi.metric('dcm_error_rms_m'))} m" for s, lo, hi in pairs)
    return {"verdict": verdict, "pairs": pairs, "closer": closer, "worse": worse, "key": key, "detail": detail}


def span_pct(pairs):
    ch = [100.0 * (b - a) / a for a, b in pairs if a and b is not None]
    if not ch:
        return "–"
    lo, hi = min(ch), max(ch)
    return f"{lo:+.0f} %" if f"{lo:+.0f}" == f"{hi:+.0f}" else f"{lo:+.0f} to {hi:+.0f} %"


# --- row 3: Fig. 4 -------------------------------------------------------------------------------

def fig4_analysis(ctx, plan):
    import phenomena_trace as pt
    runs = fc.read_runs(plan.fig4_db)
    sel = fc.select(runs, plan.base)
    groups = {}
    for r in sel:
        groups.setdefault((r.get(FIRST_FOOT), key_of(r, fc.NOISE_SEED_KEY)), []).append(r)
    pairs = []
    for (foot, seed), rs in sorted(groups.items(), key=lambda g: (str(g[0][0]) != "right", str(g[0][0]), g[0][1])):
        off = [r for r in rs if key_of(r, COM_X) == 0 and key_of(r, COM_Y) == 0]
        on = [r for r in rs if r not in off]
        if off and on:
            pairs.append({"foot": foot, "seed": seed, "off": off[0], "on": on[0],
                          "tilt_off": (fc.measures(ctx, off[0], "tilt") or {}).get("supports"),
                          "tilt_on": (fc.measures(ctx, on[0], "tilt") or {}).get("supports")})
    return {"runs": runs or [], "selected": sel, "pairs": pairs, "heel_rad": pt.HEEL_TILT_RAD}


def heel(supports, side):
    vals = [s["heel_down_max_rad"] for s in supports or [] if s["side"] == side]
    return max(vals) if vals else None


def row3(f):
    pairs = f["pairs"]
    if not pairs:
        return None
    better = [p for p in pairs if p["on"].metric("dcm_error_rms_m") < p["off"].metric("dcm_error_rms_m")
              and p["on"].metric("zmp_error_rms_m") < p["off"].metric("zmp_error_rms_m")]
    tilted = [p for p in pairs if (heel(p["tilt_off"], "L") or 0.0) > f["heel_rad"]
              and (heel(p["tilt_on"], "L") or 0.0) < heel(p["tilt_off"], "L")]
    n = len(pairs)
    verdict = ("reproduced" if len(better) == n and len(tilted) == n else
               "partly" if better or tilted else "no")
    dcm = span_pct([(p["off"].metric("dcm_error_rms_m"), p["on"].metric("dcm_error_rms_m")) for p in pairs])
    zmp = span_pct([(p["off"].metric("zmp_error_rms_m"), p["on"].metric("zmp_error_rms_m")) for p in pairs])
    heel_l = [heel(p["tilt_off"], "L") for p in pairs]
    heel_any = [max((s["heel_down_max_rad"] for s in p["tilt_off"] or []), default=None) for p in pairs]
    key = (f"A_com lowers both errors on {len(better)} of {n} (DCM {dcm}, ZMP {zmp}); left-foot heel-down "
           f"without it {span(heel_l)} rad")
    detail = (f"A_com lowers DCM and ZMP on {len(better)} of {n} runs (DCM {dcm}, ZMP {zmp}); without A_com the "
              f"left-foot support's heel-down pitch peaks at {span(heel_l)} rad (any support: {span(heel_any)}), "
              f"beyond {fc.fmt_value(f['heel_rad'])} rad and reduced by A_com on {len(tilted)} of {n}")
    return {"verdict": verdict, "key": key, "detail": detail, "better": better, "tilted": tilted}


# --- row 4: the standing push --------------------------------------------------------------------

def push_analysis(ctx, plan):
    runs = fc.read_runs(plan.push_db)
    sel = fc.select(runs, plan.base)
    out = {"runs": runs or [], "selected": sel, "gains": {}}
    for g in PUSH_GAINS:
        rs = [r for r in sel if key_of(r, KP) == g[0] and key_of(r, KI) == g[1]]
        pushed = [r for r in rs if is_pushed(r)]
        still = [r for r in rs if not is_pushed(r)]
        out["gains"][g] = {"pushed": pushed[0] if pushed else None, "still": still[0] if still else None,
                           "m": fc.measures(ctx, pushed[0], "push") if pushed else None}
    return out


def row4(p):
    a, b = (p["gains"][g] for g in PUSH_GAINS)
    if not a["m"] or not b["m"]:
        return None
    fell = [g for g in PUSH_GAINS if p["gains"][g]["pushed"].fell]
    ordering = a["m"]["overshoot_ratio"] > b["m"]["overshoot_ratio"]
    settles = b["m"]["settle_s"] is not None and (a["m"]["settle_s"] is None or b["m"]["settle_s"] < a["m"]["settle_s"])
    verdict = "no" if fell else "reproduced" if ordering and settles else "partly" if ordering or settles else "no"

    def settle(m):
        return "not settled" if m["settle_s"] is None else f"settled in {m['settle_s']:.2f} s"

    key = (f"overshoot {100 * a['m']['overshoot_ratio']:.0f} % vs {100 * b['m']['overshoot_ratio']:.0f} % "
           f"({settle(a['m'])} vs {settle(b['m'])})" + (f"; fell with {fell}" if fell else ""))
    detail = (key + f"; peak {fmt(a['m']['peak_m'])} vs {fmt(b['m']['peak_m'])} m, sign changes after it "
              f"{a['m']['sign_changes']} vs {b['m']['sign_changes']}")
    return {"verdict": verdict, "key": key, "detail": detail, "ordering": ordering, "settles": settles}


# --- row 5: the climb ----------------------------------------------------------------------------

def climb_analysis(ctx, plan):
    runs = fc.read_runs(plan.climb_db)
    return {"runs": runs or [], "selected": fc.select(runs, plan.base)}


def row5(c):
    rs = c["selected"]
    if not rs:
        return None
    lo, hi = PAPER_CLIMB_TIME_S
    ok = [r for r in rs if not r.failed and lo <= (r.metric("climb_time_s") or 0.0) <= hi]
    verdict = "reproduced" if len(ok) == len(rs) else "partly" if ok else "no"
    r = rs[0]
    key = f"{r.outcome()}, climb_time_s {fmt(r.metric('climb_time_s'), 3)}, DCM {fmt(r.metric('dcm_error_rms_m'))} m"
    detail = (key + f", ZMP {fmt(r.metric('zmp_error_rms_m'))} m, touchdown peak "
              f"{fmt(r.metric('touchdown_force_peak_n'), 0)} N")
    if len(rs) > 1:
        key, detail = (f"{len(ok)} of {len(rs)} runs; first: " + x for x in (key, detail))
    return {"verdict": verdict, "key": key, "detail": detail}


def analyze(ctx, plan):
    k, f, p, c = kp_analysis(ctx, plan), fig4_analysis(ctx, plan), push_analysis(ctx, plan), climb_analysis(ctx, plan)
    return {"kp": k, "fig4": f, "push": p, "climb": c,
            "rows": {1: row1(k), 2: row2(k), 3: row3(f), 4: row4(p), 5: row5(c)}}


def cell(row, long=False):
    return verdict_cell(row["verdict"], row["detail" if long else "key"]) if row else "not run"


# --- the document --------------------------------------------------------------------------------

def write_kp(doc, ctx, plan, a):
    k = a["kp"]
    doc.h(3, f"{plan.plant} plant")
    fc.header(doc, k["selected"], [c for c, _ in plan.commands()["kp"]] +
              ([] if k["source"] == "column" else [fc.rerun_command(plan.kp_db, "osc")]),
              note=("high-frequency DCM error from the results view's `dcm_error_hf_rms_m` and `dcm_error_peak_hz`"
                    if k["source"] == "column" else fc.trace_note(ctx, k["selected"], "osc")))
    if not k["cells"]:
        return
    doc.table(["A_cop", "onset kp (seeds)", "why, per seed"],
              [[fc.fmt_value(c), onsets_text(k, c),
                "; ".join(f"seed {fc.fmt_value(s)}: {k['cells'][(c, s)]['why'] or '–'}" for s in k["seeds"]
                          if (c, s) in k["cells"])] for c in k["cops"]])
    heads = ["A_cop", "kp"] + [f"seed {fc.fmt_value(s)}: hf rms [m] (× lowest kp), peak [Hz]; DCM / ZMP rms [m]; outcome"
                               for s in k["seeds"]]
    rows = []
    for c in k["cops"]:
        for kp in k["kps"]:
            row = [fc.fmt_value(c), fc.fmt_value(kp)]
            for s in k["seeds"]:
                e = k["cells"].get((c, s), {}).get("by_kp", {}).get(kp)
                if not e:
                    row.append("–")
                    continue
                r, h, peak = e
                low = k["cells"][(c, s)]["lowest_hf"]
                ratio = f" (× {h / low:.2f})" if h is not None and low else ""
                row.append(f"{fmt(h)}{ratio}, {fmt(peak, 2)} Hz; {fmt(r.metric('dcm_error_rms_m'))} / "
                           f"{fmt(r.metric('zmp_error_rms_m'))}; {r.outcome()}")
            rows.append(row)
    doc.table(heads, rows)


def trend_text(a, plant):
    """DCM and ZMP rms from the lowest to the highest kp at A_cop 0.01, per seed."""
    k = a["kp"]
    parts = []
    for s in k["seeds"]:
        by = k["cells"].get((HRP4_A_COP, s), {}).get("by_kp")
        if not by or len(by) < 2:
            continue
        lo, hi = by[min(by)][0], by[max(by)][0]
        parts.append(f"seed {fc.fmt_value(s)}: DCM {fmt(lo.metric('dcm_error_rms_m'))} → {fmt(hi.metric('dcm_error_rms_m'))} m, "
                     f"ZMP {fmt(lo.metric('zmp_error_rms_m'))} → {fmt(hi.metric('zmp_error_rms_m'))} m"
                     + (" (fell)" if hi.fell else ""))
    if not parts:
        return None
    return f"{plant}, A_cop {fc.fmt_value(HRP4_A_COP)}, kp {fc.fmt_value(min(k['kps']))} → {fc.fmt_value(max(k['kps']))}: " + "; ".join(parts)


def rising(a):
    """Seeds on which DCM and ZMP rms are higher at the highest kp than at the lowest (A_cop 0.01)."""
    k, out = a["kp"], []
    for s in k["seeds"]:
        by = k["cells"].get((HRP4_A_COP, s), {}).get("by_kp")
        if by and len(by) >= 2:
            lo, hi = by[min(by)][0], by[max(by)][0]
            if hi.metric("dcm_error_rms_m") > lo.metric("dcm_error_rms_m") and hi.metric("zmp_error_rms_m") > lo.metric("zmp_error_rms_m"):
                out.append(s)
    return out, len([s for s in k["seeds"] if (HRP4_A_COP, s) in k["cells"]])


def growth_pct(a):
    """Mean over the seeds of the DCM and ZMP rms change from the lowest to the highest kp (A_cop 0.01), in %."""
    k, dcm, zmp = a["kp"], [], []
    for s in k["seeds"]:
        by = k["cells"].get((HRP4_A_COP, s), {}).get("by_kp")
        if by and len(by) >= 2:
            lo, hi = by[min(by)][0], by[max(by)][0]
            dcm.append(100.0 * (hi.metric("dcm_error_rms_m") / lo.metric("dcm_error_rms_m") - 1.0))
            zmp.append(100.0 * (hi.metric("zmp_error_rms_m") / lo.metric("zmp_error_rms_m") - 1.0))
    return (sum(dcm) / len(dcm), sum(zmp) / len(zmp)) if dcm else None


def write_row2(doc, plan, a):
    r = a["rows"][2]
    doc.h(3, f"{plan.plant} plant")
    if not r:
        doc.p(f"No seed has both A_cop {ROW2_A_COP[0]} and {ROW2_A_COP[1]} at kp {fc.fmt_value(ROW2_KP)}.")
        return
    doc.table(["seed", "DCM rms [m]", "ZMP error z_m − z_qp rms [m]", "ZMP offset z_qp − z_d rms [m]"],
              [[fc.fmt_value(s)] + [f"{fmt(lo.metric(n))} → {fmt(hi.metric(n))} ({pct(lo.metric(n), hi.metric(n))})"
                                    for n in ("dcm_error_rms_m", "zmp_error_rms_m", "zmp_offset_rms_m")]
               for s, lo, hi in r["pairs"]])


def write_fig4(doc, plan, a):
    f = a["fig4"]
    doc.h(3, f"{plan.plant} plant")
    fc.header(doc, f["selected"], [c for c, _ in plan.commands()["fig4"]] + [fc.rerun_command(plan.fig4_db, "tilt")],
              note=fc.trace_note(plan.ctx, f["selected"], "tilt"))
    if not f["pairs"]:
        return
    rows = []
    for p in f["pairs"]:
        supports = []
        for off, on in zip(p["tilt_off"] or [], p["tilt_on"] or []):
            supports.append(f"SS{off['step']} ({off['side']}): {fmt(off['heel_down_max_rad'])} vs {fmt(on['heel_down_max_rad'])} rad, "
                            f"{fmt(off['heel_down_s'], 3)} vs {fmt(on['heel_down_s'], 3)} s")
        first = (p["tilt_off"] or [None])[0]
        first_on = (p["tilt_on"] or [None])[0]
        rows.append([p["foot"], fc.fmt_value(p["seed"]),
                     f"{fmt(p['off'].metric('dcm_error_rms_m'))} → {fmt(p['on'].metric('dcm_error_rms_m'))} ({pct(p['off'].metric('dcm_error_rms_m'), p['on'].metric('dcm_error_rms_m'))})",
                     f"{fmt(p['off'].metric('zmp_error_rms_m'))} → {fmt(p['on'].metric('zmp_error_rms_m'))} ({pct(p['off'].metric('zmp_error_rms_m'), p['on'].metric('zmp_error_rms_m'))})",
                     "; ".join(supports) or "not measured",
                     (f"{fmt(first['tilt_excess_rad'])} vs {fmt(first_on['tilt_excess_rad'])} rad; "
                      f"{fmt(first['heel_zmp_m'])} vs {fmt(first_on['heel_zmp_m'])} m") if first and first_on else "–",
                     f"{p['off'].outcome()} / {p['on'].outcome()}"])
    doc.table(["first swing foot", "seed", "DCM rms off → on [m]", "ZMP rms off → on [m]",
               f"per single support (stance side): heel-down max off vs on; time beyond {fc.fmt_value(f['heel_rad'])} rad off vs on",
               "SS1: root tilt over commanded; most heel-ward ZMP − pattern ZMP (off vs on)", "outcome off / on"], rows)


def write_push(doc, plan, a):
    p = a["push"]
    doc.h(3, f"{plan.plant} plant")
    fc.header(doc, p["selected"], [c for c, _ in plan.commands()["push"]] + [fc.rerun_command(plan.push_db, "push")],
              note=fc.trace_note(plan.ctx, [r for r in p["selected"] if is_pushed(r)], "push"))
    rows = []
    for g in PUSH_GAINS:
        e = p["gains"][g]
        m, r, still = e["m"], e["pushed"], e["still"]
        if not r:
            continue
        rows.append([f"({fc.fmt_value(g[0])}, {fc.fmt_value(g[1])})",
                     f"{fmt(m['peak_m'])} at {fmt(m['peak_time_s'], 2)} s" if m else "–",
                     f"{fmt(m['overshoot_m'])} ({100 * m['overshoot_ratio']:.0f} %)" if m else "–",
                     str(m["sign_changes"]) if m else "–",
                     ("not within the run" if m["settle_s"] is None else f"{m['settle_s']:.3f} s") if m else "–",
                     f"{fmt(r.metric('dcm_error_rms_m'))} / {fmt(still.metric('dcm_error_rms_m')) if still else '–'}",
                     f"{stood(r)} / {stood(still) if still else '–'}"])
    if rows:
        doc.table(["(kp, ki)", "peak e_x [m]", "overshoot [m]", "sign changes after the peak",
                   "settling (10 % of the peak, ≥ 2 mm, from the push's end)", "DCM rms pushed / unpushed [m]",
                   "outcome pushed / unpushed"], rows)


def stood(r):
    return r.outcome() if r.fell else "no fall"


def write_climb(doc, plan, a):
    c = a["climb"]
    doc.h(3, f"{plan.plant} plant")
    fc.header(doc, c["selected"], [cmd for cmd, _ in plan.commands()["climb"]])
    if c["selected"]:
        doc.table(["noise seed", "outcome", "climb_time_s", "dcm_error_rms_m", "zmp_error_rms_m", "touchdown_force_peak_n",
                   "landing_error_max_m", "landing_drift_max_m"],
                  [[fc.fmt_value(r.get(fc.NOISE_SEED_KEY)), r.outcome(), fmt(r.metric("climb_time_s"), 3),
                    fmt(r.metric("dcm_error_rms_m")), fmt(r.metric("zmp_error_rms_m")),
                    fmt(r.metric("touchdown_force_peak_n"), 1), fmt(r.metric("landing_error_max_m")),
                    fmt(r.metric("landing_drift_max_m"))] for r in c["selected"]])


def diagnosis(results):
    """The prose under the verdicts, each sentence computed from the rows it reads."""
    out = []
    trends = [t for t in (trend_text(results[p], p) for p in PLANT_ORDER if p in results) if t]
    for p in PLANT_ORDER:
        if p not in results or not results[p]["kp"]["cells"]:
            continue
        up, n = rising(results[p])
        if n:
            out.append(f"On the {p} plant raising kp " + ("degrades DCM and ZMP tracking on every seed" if len(up) == n else
                                                         f"degrades DCM and ZMP tracking on {len(up)} of {n} seeds" if up else
                                                         "does not degrade DCM and ZMP tracking together on any seed")
                       + f" (A_cop {fc.fmt_value(HRP4_A_COP)}).")
    if trends:
        out.append("DCM and ZMP rms at the lowest and the highest kp: " + "; ".join(trends) + ".")
    for p in PLANT_ORDER:
        k = results.get(p, {}).get("kp")
        if not k or not k["cells"] or len(k["kps"]) < 2:
            continue
        lo, hi = min(k["kps"]), max(k["kps"])
        peaks = {kp: [c["by_kp"][kp][2] for c in k["cells"].values() if kp in c["by_kp"]] for kp in (lo, hi)}
        failing = sorted((r for r in k["selected"] if r.failed), key=lambda r: (key_of(r, fc.NOISE_SEED_KEY), key_of(r, KP)))
        text = (f"{p}: the sagittal DCM error's spectrum peak (1–25 Hz) is at {span(peaks[hi], 2)} Hz at kp {fc.fmt_value(hi)} "
                f"against {span(peaks[lo], 2)} Hz at kp {fc.fmt_value(lo)}; ")
        if failing:
            seeds = sorted({key_of(r, fc.NOISE_SEED_KEY) for r in failing})
            text += (f"{len(failing)} of {len(k['selected'])} runs fail, on {fc.seeds_text(seeds)} ("
                     + ", ".join(f"kp {fc.fmt_value(key_of(r, KP))} A_cop {fc.fmt_value(key_of(r, COP_X))} seed "
                                 f"{fc.fmt_value(key_of(r, fc.NOISE_SEED_KEY))}" for r in failing[:12])
                     + (", …" if len(failing) > 12 else "") + ").")
        else:
            text += f"none of the {len(k['selected'])} runs fails."
        out.append(text[0].upper() + text[1:])
    for p in PLANT_ORDER:
        rows = results.get(p, {}).get("rows", {})
        missing = [str(i) for i in SHORT if rows.get(i) and rows[i]["verdict"] == "no"]
        partly = [str(i) for i in SHORT if rows.get(i) and rows[i]["verdict"] == "partly"]
        if missing or partly:
            out.append(f"On the {p} plant " + "; ".join(
                x for x in ((f"not reproduced: row{'s' if len(missing) > 1 else ''} {', '.join(missing)}" if missing else ""),
                            (f"partly: row{'s' if len(partly) > 1 else ''} {', '.join(partly)}" if partly else "")) if x) + ".")
    growth = {p: growth_pct(results[p]) for p in PLANT_ORDER if p in results}
    if all(growth.get(p) for p in PLANT_ORDER):
        k = results["realistic"]["kp"]
        text = (f"From kp {fc.fmt_value(min(k['kps']))} to {fc.fmt_value(max(k['kps']))} (A_cop {fc.fmt_value(HRP4_A_COP)}, "
                "mean over the seeds) the DCM and ZMP errors change by " + ", ".join(
                    f"{growth[p][0]:+.0f} % and {growth[p][1]:+.0f} % on the {p} plant" for p in PLANT_ORDER))
        if growth["realistic"][0] > 2 * max(growth["rigid"][0], 0.0):
            text += (": without the ankle bushes (rigid) the gains matter much less, so the bushes are what makes them "
                     "matter, as the paper's \"elephant in the room\" says")
        out.append(text + ".")
    f = results.get("realistic", {}).get("rows", {}).get(3)
    if f:
        pairs = results["realistic"]["fig4"]["pairs"]
        right = [q for q in pairs if q["tilt_off"]]
        beyond = [(q, s) for q in right for s in q["tilt_off"] if s["heel_down_max_rad"] > results["realistic"]["fig4"]["heel_rad"]]
        if beyond:
            sides = sorted({s["side"] for _, s in beyond})
            with_com = [next((t["heel_down_max_rad"] for t in q["tilt_on"] or [] if t["step"] == s["step"]), None)
                        for q, s in beyond]
            out.append(f"On the realistic plant, without A_com, the stance sole tilts heel-down beyond "
                       f"{fc.fmt_value(results['realistic']['fig4']['heel_rad'])} rad in {len(beyond)} single supports of "
                       f"{len(right)} runs (stance side {', '.join(sides)}, SS" + ", SS".join(str(s["step"]) for _, s in beyond)
                       + f": {span([s['heel_down_max_rad'] for _, s in beyond])} rad); with A_com the same supports peak at "
                       f"{span(with_com)} rad.")
        else:
            out.append("On the realistic plant no single support tilts heel-down beyond "
                       f"{fc.fmt_value(results['realistic']['fig4']['heel_rad'])} rad without A_com.")
    return out


def write(ctx):
    results = {p.plant: analyze(ctx, p) for p in plans(ctx)}
    if not any(a["kp"]["runs"] or a["climb"]["runs"] or a["fig4"]["runs"] or a["push"]["runs"] for a in results.values()):
        return None, [{"row": str(i), "finding": SHORT[i]} for i in SHORT]
    doc = Document()
    doc.h(1, "Does the simulation behave like HRP-4?")
    doc.p("Generated by `scripts/findings.py` (`make findings`) from the databases named in each header; "
          "the phenomena documented on HRP-4 (and in the authors' Choreonoid model), measured on three plants: "
          + "; ".join(f"**{p}** (`{' '.join(fc.PLANTS[p])}`)" for p in PLANT_ORDER)
          + ". \"Failed\" means fell, or missed a step (`steps_completed` < `steps_planned`).")
    doc.h(2, "Verdicts")
    doc.table(["#", "documented on HRP-4"] + list(PLANT_ORDER),
              [[str(i), DOCUMENTED[i]] + [cell(results[p]["rows"][i], long=True) for p in PLANT_ORDER] for i in DOCUMENTED])
    doc.p("Verdicts: **reproduced** when the documented behaviour holds on every seed (every run) of the row, "
          "**partly** when it holds on some or holds in part, **no** when on none. "
          f"Row 1: the onset kp is the first kp whose high-frequency DCM error exceeds {HF_RATIO} × the lowest kp's, "
          f"or that fails; reproduced when it is at most kp {fc.fmt_value(HRP4_KP_ONSET)} at A_cop "
          f"{fc.fmt_value(HRP4_A_COP)} and strictly earlier at the largest A_cop than at the smallest (never later in "
          f"between) on every seed. Row 2: ZMP error lower and DCM error higher at A_cop {ROW2_A_COP[1]} than "
          f"{ROW2_A_COP[0]} (kp {fc.fmt_value(ROW2_KP)}). Row 3: A_com lowers both errors, and without it the "
          "left-foot support's sole tilts heel-down beyond the threshold, less with it. Row 4: larger overshoot with "
          "(1, 10) than with (2, 5), and (2, 5) settles (earlier). Row 5: no fall, every step, climb time within "
          f"{fc.fmt_value(PAPER_CLIMB_TIME_S[0])}–{fc.fmt_value(PAPER_CLIMB_TIME_S[1])} s.")
    text = diagnosis(results)
    if text:
        doc.h(2, "What it says")
        doc.items(text)
    plan_of = {p.plant: p for p in plans(ctx)}
    doc.h(2, "1. kp × A_cop: onset of oscillation or failure")
    doc.p(f"Per A_cop and noise seed, the onset kp is the first kp whose high-frequency DCM error rms exceeds {HF_RATIO} × "
          "that of the lowest kp, or that fails. High-frequency DCM error: the results view's `dcm_error_hf_rms_m` when "
          "every run of the database has it, else `scripts/phenomena_trace.py osc` on the run's trace (the DCM error "
          "from the first single support on, minus its 0.5 s centred moving average: rms of its norm; peak: the "
          "spectrum peak of the sagittal (x) DCM error in 1–25 Hz).")
    for p in PLANT_ORDER:
        write_kp(doc, ctx, plan_of[p], results[p])
    # Rows 2-5: a heading, what the numbers are, then one block per plant.
    later_rows = [
        (f"2. A_cop {ROW2_A_COP[0]} → {ROW2_A_COP[1]} at kp {fc.fmt_value(ROW2_KP)}", "The same sweeps as row 1 (headers above).",
         write_row2),
        ("3. Fig. 4: CoM admittance off (0, 0) against on (20, 10)",
         "Heel tilt from `scripts/phenomena_trace.py tilt`: per single support, the stance sole's largest heel-down "
         "pitch (−`left_sole_pitch_rad` or −`right_sole_pitch_rad`, truth, the toe lifting) and the time beyond the "
         "threshold; the stance side is the foot the wrench QP loads.", write_fig4),
        ("4. Standing push",
         "`scripts/phenomena_trace.py push` on the pushed runs' traces, the push's time and duration read from the "
         "run's config: DCM error e_x minus its pre-push mean; overshoot = largest opposite-sign excursion after the "
         "peak; settling = until |e_x| stays within 10 % of the peak (at least 2 mm).", write_push),
        ("5. The climb", None, write_climb),
    ]
    for heading, text, writer in later_rows:
        doc.h(2, heading)
        if text:
            doc.p(text)
        for p in PLANT_ORDER:
            writer(doc, plan_of[p], results[p])
    rows = [{"row": str(i), "finding": SHORT[i], **{p: cell(results[p]["rows"][i]) for p in PLANT_ORDER}}
            for i in SHORT]
    return doc, rows


def stages(ctx):
    return [lambda c: [t for p in plans(c) for t in p.sweep_tasks()],
            lambda c: [t for p in plans(c) for t in p.trace_tasks()]]


def outputs(ctx):
    return [x for p in plans(ctx) for db in (p.kp_db, p.fig4_db, p.push_db, p.climb_db)
            for x in (db, db + "-wal", db + "-shm")] + [ctx.path("measures"), ctx.path("traces")]


SECTION = fc.Section("phenomena", "phenomena.md", stages, write, outputs)
