"""docs/findings/convergence.md: the paper staircase against the physics rate (`scene.physics_rate_hz`),
noise seed 0, in both engines on the realistic (the default), ideal and rigid plants: the table of
default rates (runner/config/ConvergedPhysicsRate.h) is read from it. Candidate rates the
validation refuses (the 5 ms control period must be a whole number of physics steps; MuJoCo's
contact time constant at least two) are listed with stairlab's message, from `stairlab sweep
--dry-run`. Each rate is compared with the highest one (4 kHz); the converged
rate is the lowest rate from which every rate up to the highest has the same falls and steps and
DCM, ZMP and CoM rms errors within TOLERANCE of it (issue 21: the default physics rate is the
largest step within 3 % of 4 kHz; runner/sim/README.md, step-size dependence)."""

import subprocess

import findings_common as fc
from findings_common import Document, fmt

CLIMB_FILE = "experiments/paper-airbus-staircase.yaml"
CANDIDATE_RATES_HZ = [200, 400, 600, 800, 1000, 2000, 4000]
SMOKE_RATES_HZ = [250, 1000, 2000]
CONFIGS = [("bullet", "realistic"), ("bullet", "ideal"), ("bullet", "rigid"), ("mujoco", "ideal"), ("mujoco", "realistic"),
           ("mujoco", "rigid"), ("bullet", "implicit"), ("mujoco", "explicit")]
SMOKE_CONFIGS = [("bullet", "realistic"), ("mujoco", "realistic")]
# The realistic plant with the other ankle-bush law than its engine's default (`auto`: implicit in
# MuJoCo, explicit in Bullet), for comparison (not summary columns).
PLANT_WORDS = {**fc.PLANTS,
               "implicit": fc.PLANTS["realistic"] + ["simulation.plant.ankle.ankle_integration=implicit"],
               "explicit": fc.PLANTS["realistic"] + ["simulation.plant.ankle.ankle_integration=explicit"]}
INTEGRATION_KEY = "simulation.plant.ankle.ankle_integration"
TITLES = {"explicit": "realistic plant, explicit ankle bushes (the former law, for comparison)",
          "implicit": "realistic plant, implicit ankle-bush rows (experimental in Bullet, for comparison)"}
TOLERANCE = 0.03
TRACKING = ["dcm_error_rms_m", "zmp_error_rms_m", "com_error_rms_m"]
COLUMNS = ["climb_time_s", "dcm_error_rms_m", "dcm_error_max_m", "zmp_error_rms_m", "com_error_rms_m",
           "touchdown_force_peak_n", "landing_error_max_m", "wall_time_s"]
DIGITS = {"climb_time_s": 3, "touchdown_force_peak_n": 0, "wall_time_s": 1}


def configs(ctx):
    return SMOKE_CONFIGS if ctx.smoke else CONFIGS


def words(ctx, engine, plant):
    return PLANT_WORDS[plant] + [f"scene.engine={engine}", f"{fc.NOISE_SEED_KEY}=0"] + (["scene.num_steps=1"] if ctx.smoke else [])


def db(ctx, engine, plant):
    return ctx.db(f"convergence-{engine}-{plant}")


def refusals_path(ctx):
    return ctx.path("convergence-refused.json")


def check_rates(ctx):
    """{f"{engine}-{plant}": {rate: None (accepted) or stairlab's message}}, by `sweep --dry-run`."""
    known = fc.load_json(refusals_path(ctx)) or {}
    rates = SMOKE_RATES_HZ if ctx.smoke else CANDIDATE_RATES_HZ
    changed = False
    for engine, plant in configs(ctx):
        entry = known.setdefault(f"{engine}-{plant}", {})
        for rate in rates:
            if str(rate) in entry:
                continue
            argv = [ctx.stairlab, "sweep", CLIMB_FILE] + words(ctx, engine, plant) + [
                f"{fc.RATE_KEY}={rate}", "--db", fc.rel(ctx.path("dry-run.db")), "--dry-run"]
            p = subprocess.run(argv, cwd=fc.ROOT, capture_output=True, text=True)
            entry[str(rate)] = None if p.returncode == 0 else (p.stderr.strip().splitlines() or ["refused"])[-1]
            changed = True
    if changed:
        fc.save_json(refusals_path(ctx), known)
    return known


def commands(ctx, engine, plant, known):
    rates = SMOKE_RATES_HZ if ctx.smoke else CANDIDATE_RATES_HZ
    entry = known.get(f"{engine}-{plant}", {})
    return [(rate, ctx.sweep(CLIMB_FILE, words(ctx, engine, plant) + [f"{fc.RATE_KEY}={rate}"], db(ctx, engine, plant)))
            for rate in rates if entry.get(str(rate), "unchecked") is None]


def stages(ctx):
    def sweeps(c):
        known = check_rates(c)
        # Highest rates first: the longest runs start first, so the pool ends together.
        return [fc.Task(f"{e} {p} {rate} Hz", argv, c.path("logs", f"convergence-{e}-{p}-{rate}.log"))
                for e, p in configs(c) for rate, argv in sorted(commands(c, e, p, known), key=lambda x: -x[0])]
    return [sweeps]


def analysis(ctx, engine, plant):
    runs = fc.read_runs(db(ctx, engine, plant))
    sel = sorted(fc.select(runs, words(ctx, engine, plant)), key=lambda r: float(r.get(fc.RATE_KEY)))
    if not sel:
        return {"runs": runs or [], "selected": sel, "converged": None}
    top = sel[-1]

    def rel(r, name):
        a, b = r.metric(name), top.metric(name)
        return None if a is None or not b else (a - b) / b

    def agrees(r):
        return (r.fell == top.fell and r.metric("steps_completed") == top.metric("steps_completed")
                and all(rel(r, n) is not None and abs(rel(r, n)) <= TOLERANCE for n in TRACKING))

    converged = None
    for i, r in enumerate(sel):
        if all(agrees(s) for s in sel[i:]):
            converged = r
            break
    return {"runs": runs or [], "selected": sel, "top": top, "rel": rel, "converged": converged}


def write(ctx):
    known = fc.load_json(refusals_path(ctx)) or {}
    results = {(e, p): analysis(ctx, e, p) for e, p in configs(ctx)}
    if not any(a["runs"] for a in results.values()):
        return None, [{"row": "rate", "finding": f"the physics rate is converged (tracking within {100 * TOLERANCE:.0f} % of the highest rate)"}]
    doc = Document()
    doc.h(1, "Convergence with the physics rate")
    doc.p("Generated by `scripts/findings.py`: the paper's experiment at each physics rate, noise seed 0, with the "
          "ankle bushes at their default law (`simulation.plant.ankle.ankle_integration: auto`: implicit in MuJoCo, "
          "explicit in Bullet) and, for comparison, the other law. "
          "The converged rate is the lowest rate from which every rate up to the highest has the same falls and steps "
          f"as the highest and DCM, ZMP and CoM rms errors within {100 * TOLERANCE:.0f} % of the highest rate's; the "
          "default physics rate of each engine and plant is its converged rate (runner/config/ConvergedPhysicsRate.h, "
          "docs/simulation.md).")
    cells = {}
    for (engine, plant), a in results.items():
        doc.h(2, f"{engine}, {TITLES.get(plant, plant + ' plant')}")
        fc.header(doc, a["selected"], [argv for _, argv in commands(ctx, engine, plant, known)],
                  note=f"ankle bush integration (`{INTEGRATION_KEY}`): " + fc.value_list(fc.values(a["selected"], INTEGRATION_KEY)))
        refused = {r: msg for r, msg in (known.get(f"{engine}-{plant}") or {}).items() if msg}
        if refused:
            doc.p("Refused by the validation: " + "; ".join(f"{r} Hz (`{msg.replace(fc.ROOT + '/', '')}`)"
                                                            for r, msg in sorted(refused.items(), key=lambda x: float(x[0]))))
        sel = a["selected"]
        if not sel:
            continue
        doc.table([fc.RATE_KEY, "outcome"] + COLUMNS,
                  [[fc.fmt_value(r.get(fc.RATE_KEY)), r.outcome()] + [fmt(r.metric(n), DIGITS.get(n, 4)) for n in COLUMNS]
                   for r in sel])
        top = a["top"]
        doc.p(f"Relative difference to {fc.fmt_value(top.get(fc.RATE_KEY))} Hz:")
        names = [n for n in COLUMNS if n != "wall_time_s"]
        doc.table([fc.RATE_KEY] + names,
                  [[fc.fmt_value(r.get(fc.RATE_KEY))] + [("–" if a["rel"](r, n) is None else f"{100 * a['rel'](r, n):+.2f} %")
                                                        for n in names] for r in sel[:-1]])
        c = a["converged"]
        if c is None or c is top:  # the highest rate agreeing with itself is no convergence
            text, verdict = f"not converged: no rate below {fc.fmt_value(top.get(fc.RATE_KEY))} Hz agrees with it", "no"
        else:
            worst = max(abs(a["rel"](r, n)) for r in sel[sel.index(c):-1] for n in TRACKING) if c is not top else 0.0
            text = (f"converged from {fc.fmt_value(c.get(fc.RATE_KEY))} Hz (DCM, ZMP, CoM rms within {100 * worst:.1f} % "
                    f"of {fc.fmt_value(top.get(fc.RATE_KEY))} Hz from there up)")
            below = [r for r in sel if float(r.get(fc.RATE_KEY)) < float(c.get(fc.RATE_KEY))]
            if below:
                text += "; below: " + ", ".join(f"{fc.fmt_value(r.get(fc.RATE_KEY))} Hz {r.outcome()}" for r in below)
            verdict = "converged"
        doc.p(f"**{text}**.")
        fallen = [r for r in sel if r.fell and c is not None and float(r.get(fc.RATE_KEY)) < float(c.get(fc.RATE_KEY))]
        if fallen:
            doc.p("Rates below that fall: " + ", ".join(f"{fc.fmt_value(r.get(fc.RATE_KEY))} Hz at "
                                                      f"{fmt(r.metric('fall_time_s'), 2)} s" for r in fallen) + ".")
        if plant in fc.PLANTS:
            cells[(engine, plant)] = fc.verdict_cell(verdict, text)
    rows = []
    for engine in ("bullet", "mujoco"):
        row = {p: cells[(e, p)] for (e, p) in cells if e == engine}
        if row:
            rows.append({"row": f"rate ({engine})", "finding": f"the physics rate is converged in {engine}", **row})
    return doc, rows


def outputs(ctx):
    return [db(ctx, e, p) + x for e, p in CONFIGS for x in ("", "-wal", "-shm")] + [refusals_path(ctx)]


SECTION = fc.Section("convergence", "convergence.md", stages, write, outputs)
