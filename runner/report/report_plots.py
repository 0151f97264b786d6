"""The report's figures (matplotlib, Agg): success maps, tracking curves, the Pareto scatter, the
Fig. 4 intervals and the kp x A_cop plane; each saved as PNG and SVG with no date or version in
the file, so the same database gives the same bytes."""

import math
import os
import sys

from report_analysis import ERROR_METRICS, TRACKING_METRICS
from report_data import canonical, fmt, same, short
from report_statistics import CONFIDENCE, mean

DPI = 100
MAX_MAP_PAIRS = 6

try:
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "stairlab-report"
    import matplotlib.pyplot as plt
except ImportError:
    print("render_report.py: error: python3-matplotlib is not installed: run scripts/install-deps.sh", file=sys.stderr)
    sys.exit(2)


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
    """Per design axis, one panel per tracking metric the runs stored; [(plot name, group, labels)]."""
    made = []
    metrics = [m for m in TRACKING_METRICS if any(r.metric(m[0]) is not None for r in study.runs)]
    for g in study.groups:
        selected = [r for r in study.runs if study.others_at_paper(r, [g])]
        xs = sorted({study.value(r, g[0]) for r in selected}, key=str)
        if len(xs) < 2 or any(isinstance(v, str) for v in xs) or not metrics:
            continue
        fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 3.2), squeeze=False)
        for ax, (name, label) in zip(axes[0], metrics):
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
        made.append((plots.save(fig, f"tracking-{short(g[0])}"), g, [label for _, label in metrics]))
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
