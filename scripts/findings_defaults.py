"""docs/findings/defaults.md: the defaults that follow the paper's released code where its text
gives a robot unlike HRP-4, and the one that departs from the code where it was measured worse here
(docs/controller.md), each against the other value on the paper staircase over noise seeds
0-2; the gyro calibration at rest against none over noise seeds 0-49; and the highest rise
climbed with the default and an earlier CoM lift, and with the code's CoM task joints."""

import findings_common as fc
from findings_common import fmt

CLIMB_FILE = "experiments/paper-airbus-staircase.yaml"
PLANT = "realistic"
SEEDS = [0, 1, 2]
# (label, override words): the default, each departure back to the text's / former value, all four.
EARLIER_LIFT = ["gait.com_lift_before_s=1.0", "gait.com_lift_after_s=0.8"]
VARIANTS = [
    ("default", []),
    ("pelvis_weight 10 (the text's)", ["stabilizer.ik.pelvis_weight=10"]),
    ("swing_height_profile knots (former default)", ["gait.swing_height_profile=knots"]),
    ("com_joints legs (the code's)", ["stabilizer.ik.com_joints=legs"]),
    ("touchdown from 1/3 of single support (former default)", ["stabilizer.touchdown.touchdown_min_progress=0.3333333333333333"]),
    ("the text's pelvis weight and all former defaults",
     ["stabilizer.ik.pelvis_weight=10", "gait.swing_height_profile=knots",
      "stabilizer.touchdown.touchdown_min_progress=0.3333333333333333"]),
]
# The defaults of the keys VARIANTS change (the field lists'), to tell a variant's runs apart.
DEFAULTS = {"stabilizer.ik.pelvis_weight": "100", "gait.swing_height_profile": "half_swing",
            "stabilizer.ik.com_joints": "all", "stabilizer.touchdown.touchdown_min_progress": "0.6666666666666666",
            "gait.com_lift_before_s": "0.3", "gait.com_lift_after_s": "0.6"}
COLUMNS = [("base_tilt_max_rad", 3), ("touchdown_force_peak_n", 0), ("dcm_error_rms_m", 4), ("zmp_error_rms_m", 4),
           ("dcm_error_hf_rms_m", 4)]
CAL_KEY = "simulation.plant.sensors.gyro_calibration_s"
CAL_SEEDS = list(range(50))
CHUNK = 5
RISES = [0.20, 0.21, 0.22, 0.23]
RISE_SEEDS = [0, 1]
LIFTS = [("default lift (0.3 s before, 0.6 s after: delayed, the paper's mitigation)", []),
         ("earlier lift (1.0 s before, 0.8 s after)", EARLIER_LIFT),
         ("default lift, com_joints legs (the code's)", ["stabilizer.ik.com_joints=legs"])]


def seeds(ctx):
    return SEEDS[:1] if ctx.smoke else SEEDS


def base(ctx):
    return fc.PLANTS[PLANT] + ["scene.engine=bullet"] + (["scene.num_steps=1"] if ctx.smoke else [])


def db(ctx):
    return ctx.db("defaults-bullet-realistic")


def seed_word(values):
    return f"{fc.NOISE_SEED_KEY}=" + ",".join(str(s) for s in values)


def variant_commands(ctx):
    return [ctx.sweep(CLIMB_FILE, base(ctx) + words + [seed_word(seeds(ctx))], db(ctx)) for _, words in VARIANTS]


def calibration_commands(ctx):
    s = CAL_SEEDS[:2] if ctx.smoke else CAL_SEEDS
    return [ctx.sweep(CLIMB_FILE, base(ctx) + [f"{CAL_KEY}=0", seed_word(s[i:i + CHUNK])], db(ctx))
            for i in range(0, len(s), CHUNK)]


# The paper's plan at every rise: above 0.185 m the gait would derive these (issue 22,
# runner/experiment/SceneDerivation.cpp; its own findings: findings_beyond.py).
PAPER_PLAN = {"gait.swing_height_m": "0.24", **fc.PAPER_HIGH_RISE_PLAN}


def pinned(words):
    given = {w.split("=", 1)[0] for w in words}
    return words + [f"{k}={v}" for k, v in PAPER_PLAN.items() if k not in given]


def rise_commands(ctx):
    rises = RISES[2:3] if ctx.smoke else RISES
    return [ctx.sweep(CLIMB_FILE, base(ctx) + pinned(words) + ["scene.step_height_m=" + ",".join(str(r) for r in rises),
                                                               seed_word(RISE_SEEDS[:1] if ctx.smoke else RISE_SEEDS)], db(ctx))
            for _, words in LIFTS]


def stages(ctx):
    def tasks(c):
        argvs = variant_commands(c) + calibration_commands(c) + rise_commands(c)
        return [fc.Task(f"defaults sweep {i + 1}", argv, c.path("logs", f"defaults-{i}.log")) for i, argv in enumerate(argvs)]
    return [tasks]


def pick(runs, words, seeds_, calibrated=True, rise=0.185):
    """The done runs of `words` on `seeds_`: each key VARIANTS change at its override or default,
    the gyro calibrated or not, the given rise; sorted by noise seed."""
    given = dict(w.split("=", 1) for w in words)
    expected = {k: given.get(k, v) for k, v in DEFAULTS.items()}
    expected["scene.step_height_m"] = rise
    sel = [r for r in fc.select(runs, words + [seed_word(seeds_)])
           if all(fc.same(r.get(k), v) for k, v in expected.items())
           and fc.same(r.get(CAL_KEY), 0) != calibrated]
    return sorted(sel, key=lambda r: float(r.get(fc.NOISE_SEED_KEY)))


def per_seed(sel, text):
    return " / ".join(text(r) for r in sel) or "–"


def write(ctx):
    runs = fc.read_runs(db(ctx))
    if not runs:
        return None, [{"row": "defaults", "finding": "the paper's code's values as the defaults"}]
    doc = fc.Document()
    doc.h(1, "The paper's code as the default robot")
    doc.p("Generated by `scripts/findings.py`. Where the paper's text and its released code "
          "(lipm_walking_controller v1.0, v1.1 = the Airbus demonstrator, through HEAD) differ, stairlab defaults to the "
          "code where it is measured no worse (docs/controller.md). Each row puts one default back to the "
          "text's, the code's or the former value; "
          "the columns give the three noise seeds' values in seed order. `base_tilt_max_rad` is the root link's "
          "largest tilt from vertical (the lean), `touchdown_force_peak_n` the largest sensed vertical force within "
          "0.1 s of a touchdown (the robot weighs 373 N).")
    variant_runs = [pick(runs, base(ctx) + words, seeds(ctx)) for _, words in VARIANTS]
    fc.header(doc, [r for sel in variant_runs for r in sel], variant_commands(ctx))
    doc.table(["configuration", "outcome"] + [n for n, _ in COLUMNS],
              [[label, per_seed(sel, lambda r: r.outcome())]
               + [per_seed(sel, lambda r, n=name, d=digits: fmt(r.metric(n), d)) for name, digits in COLUMNS]
               for (label, _), sel in zip(VARIANTS, variant_runs)])
    code_runs, text_runs = variant_runs[0], variant_runs[-1]  # the defaults; the text's and former values
    verdict_key = ""
    if code_runs and text_runs:
        def worst(sel, name):
            return max(r.metric(name) for r in sel)
        lean_c, lean_t = worst(code_runs, "base_tilt_max_rad"), worst(text_runs, "base_tilt_max_rad")
        td_c, td_t = worst(code_runs, "touchdown_force_peak_n"), worst(text_runs, "touchdown_force_peak_n")
        verdict_key = (f"lean {fmt(lean_t, 3)} → {fmt(lean_c, 3)} rad, touchdown peak {fmt(td_t, 0)} → {fmt(td_c, 0)} N "
                       f"(text and former values → defaults, worst of {fc.seeds_text(seeds(ctx))})")
        doc.p(f"With the text's pelvis weight and the former defaults the root link leans up to {fmt(lean_t, 3)} rad and "
              f"touchdowns peak at {fmt(td_t, 0)} N; with the defaults, {fmt(lean_c, 3)} rad and {fmt(td_c, 0)} N.")

    doc.h(2, "Gyro calibration at rest")
    uncal = pick(runs, base(ctx), CAL_SEEDS[:2] if ctx.smoke else CAL_SEEDS, calibrated=False)
    fc.header(doc, uncal, calibration_commands(ctx))
    if uncal:
        failed = [r for r in uncal if r.failed]
        falls = sum(1 for r in uncal if r.fell)
        lo, hi = fc.clopper_pearson(falls, len(uncal))
        doc.p(f"Without the calibration (`{CAL_KEY}=0`: the attitude filter starts from zero bias) "
              f"{len(uncal) - len(failed)} of {len(uncal)} seeds climb every step; {falls} fall (95 % Clopper–Pearson "
              f"{100 * lo:.1f}–{100 * hi:.1f} %). With it (the default): `noise.md`.")
        if failed:
            doc.table(["noise seed", "outcome", "fall_reason", "fall_time_s", "steps_completed"],
                      [[fc.fmt_value(r.get(fc.NOISE_SEED_KEY)), r.outcome(), r.m.get("fall_reason") or "–",
                        fmt(r.metric("fall_time_s"), 3), fc.fmt_int(r.metric("steps_completed"))] for r in failed])

    doc.h(2, "The highest rise")
    doc.p("The paper's tuning and timing on five rises of each height (24 cm runs), with the default CoM lift window and "
          "an earlier one: outcome per noise seed.")
    rise_seeds = RISE_SEEDS[:1] if ctx.smoke else RISE_SEEDS
    at = {(label, rise): pick(runs, base(ctx) + words, rise_seeds, rise=rise) for label, words in LIFTS for rise in RISES}
    fc.header(doc, [r for sel in at.values() for r in sel], rise_commands(ctx))
    doc.table(["CoM lift", "step_height_m", "outcome per noise seed"],
              [[label, fmt(rise, 2), per_seed(sel, lambda r: r.outcome())] for (label, rise), sel in at.items() if sel])
    highest = {}
    for (label, rise), sel in at.items():
        if sel and not any(r.failed for r in sel):
            highest[label] = max(highest.get(label, 0.0), rise)
    for label, h in highest.items():
        doc.p(f"Highest rise climbed on every seed with the {label}: {fmt(h, 2)} m.")
    default_label = LIFTS[0][0]
    above = [r for (label, rise), sel in at.items() if label == default_label and rise > highest.get(default_label, 0.0)
             for r in sel if r.fell]
    if above:
        first = min(above, key=lambda r: r.get("scene.step_height_m", 0.0))
        doc.p("The first failure above it, where it happens in the plan: " + failure_site(first) + ". "
              "The swing path plays no part (that foot landed at the end of the previous single support); only the CoM "
              "height during the weight transfer does: the earlier lift, which raises the CoM before the double support, "
              "climbs the next rise (table above), while the paper's code lifts later still (its "
              "CoM height reference moves to the upper contact when the single support on it starts).")
    rows_out = [{"row": "defaults", "finding": "the defaults (the paper's code's pelvis weight and swing law) keep the robot upright",
                 PLANT: fc.verdict_cell("yes" if verdict_key else "not run", verdict_key)}]
    if highest:
        rows_out.append({"row": "rise", "finding": "the highest rise climbed at the paper's timing",
                         PLANT: fc.verdict_cell(", ".join(f"{fmt(h, 2)} m ({l.split(' (')[0]})" for l, h in highest.items()), "")})
    return doc, rows_out


def phase_at(run, t_s):
    """(phase name, swing index, seconds into the phase) of the footstep plan at t_s, from the run's
    timing keys (stairs, both feet per tread)."""
    init, ss, ds = (float(run.get(k)) for k in ("gait.initial_double_support_s", "gait.single_support_s",
                                                  "gait.double_support_s"))
    if t_s < init:
        return "initial double support", -1, t_s
    k, into = divmod(t_s - init, ss + ds)
    return ("single support", int(k), into) if into < ss else ("double support", int(k), into - ss)


def failure_site(run):
    """One sentence: the link, the nosing it touched (tread index from the contact point), the phase
    of the plan and the foot under load at the fall."""
    reason = run.m.get("fall_reason") or ""
    rise, run_m, riser0 = (float(run.get(k)) for k in ("scene.step_height_m", "scene.step_length_m",
                                                         "scene.first_riser_x_m"))
    t = run.metric("fall_time_s") or 0.0
    phase, swing, into = phase_at(run, t)
    first = str(run.get("gait.first_swing_foot", "right"))
    other = "left" if first == "right" else "right"
    text = f"at {fmt(rise, 2)} m (noise seed {fc.fmt_value(run.get(fc.NOISE_SEED_KEY))}) `{reason}` at {fmt(t, 3)} s, "
    text += f"{fmt(into, 3)} s into {phase} {swing + 1}"
    if "@(" in reason:
        x, _, z = (float(v) for v in reason.split("@(")[1].rstrip(")").split(","))
        riser = round((x - riser0) / run_m) + 1
        text += (f"; the point is riser {riser}'s nosing (x {fmt(x, 3)} m = first riser + {riser - 1} runs, "
                 f"z {fmt(z, 3)} m, {fmt(riser * rise - z, 3)} m below its tread)")
    if phase == "single support" and swing >= 1:
        stance = other if swing % 2 == 0 else first
        text += f", with the weight on the {stance} foot that swing {swing} put on tread {(swing - 1) // 2 + 1}"
    elif phase == "double support":
        stance = first if swing % 2 == 0 else other
        text += f", while the weight moves onto the {stance} foot that swing {swing + 1} put on tread {swing // 2 + 1}"
    return text


def outputs(ctx):
    return [db(ctx) + x for x in ("", "-wal", "-shm")]


SECTION = fc.Section("defaults", "defaults.md", stages, write, outputs)
