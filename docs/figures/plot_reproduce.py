#!/usr/bin/python3
"""Plots a summary CSV of handtrack_reproduce, after the panels of the paper's Fig. 2.

    /usr/bin/python3 docs/figures/plot_reproduce.py SUMMARY_CSV OUTPUT_PNG EXPERIMENT

EXPERIMENT is budget, distance, noise, viewpoint or init; SUMMARY_CSV is the
DIR/<experiment>_summary.csv that handtrack_reproduce writes (one row per cell, with the
median, mean, min and max over the repetitions of the per-sequence error Delta). handtrack_reproduce
draws its own DIR/<experiment>.png in-process (OpenCV, examples/reproduce_plots.cpp) and does not
run this script; run it by hand for a matplotlib drawing (docs/images/reproduce_*.png) or to plot
merged summary CSVs. Needs Debian's python3-matplotlib (the python3 first on PATH may not see it).

  budget     median Delta vs generations, one line per particle count (Fig. 2a)
  distance   median Delta vs mean distance of the hand from the camera (Fig. 2b)
  noise      two panels: median Delta vs depth noise sigma, and vs the fraction of flipped
             skin labels; the cell with both noises at their largest is marked (Fig. 2c)
  viewpoint  one bar per camera placement (Fig. 2d)
  init       the histogram of single-frame estimation errors (Fig. 4); SUMMARY_CSV is then
             DIR/init_histogram.csv
  scene      realistic synthetic scenes (docs/scenes.md): one panel per distance, one group
             of bars per scene row (median Delta, the whisker up to the p90), colour + depth
             and depth only, and the paper's skin segmentation on the full scene
Error bars span the min..max over the repetitions.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

EXPERIMENTS = ("budget", "distance", "noise", "viewpoint", "init", "scene")


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no rows")
    for r in rows:
        for k in ("median_delta_mm", "mean_delta_mm", "min_delta_mm", "max_delta_mm",
                  "distance_mm", "depth_noise_mm", "skin_flip_fraction",
                  "azimuth_deg", "elevation_deg"):
            r[k] = float(r[k])
        for k in ("particles", "generations", "repetitions", "frames"):
            r[k] = int(r[k])
    return rows


def errorbars(rows):
    return [[r["median_delta_mm"] - r["min_delta_mm"] for r in rows],
            [r["max_delta_mm"] - r["median_delta_mm"] for r in rows]]


def subtitle(rows, budget=True):
    reps = sorted({r["repetitions"] for r in rows})
    frames = sorted({r["frames"] for r in rows})
    text = (f"median over {'/'.join(map(str, reps))} repetition(s) of a "
            f"{'/'.join(map(str, frames))}-frame sequence")
    if budget:
        text += f", {rows[0]['particles']} particles x {rows[0]['generations']} generations"
    return text


def plot_budget(rows, ax):
    for p in sorted({r["particles"] for r in rows}):
        mine = sorted((r for r in rows if r["particles"] == p), key=lambda r: r["generations"])
        ax.errorbar([r["generations"] for r in mine], [r["median_delta_mm"] for r in mine],
                    yerr=errorbars(mine), marker="o", capsize=3, label=f"{p} particles")
    ax.plot([25], [5.0], "x", color="grey", markersize=10, linestyle="none",
            label="paper: ≈ 5 mm at 64 x 25")
    ax.set_xlabel("PSO generations")
    ax.set_ylabel("median error Δ (mm)")
    ax.set_title("Error vs PSO budget (cf. paper Fig. 2a)\n"
                 + subtitle(rows, budget=False) + ", 500 mm, no noise", fontsize=10)
    ax.legend(title=f"{rows[0]['repetitions']} repetition(s)")
    ax.set_ylim(bottom=0)


def plot_distance(rows, ax):
    rows = sorted(rows, key=lambda r: r["distance_mm"])
    ax.errorbar([r["distance_mm"] for r in rows], [r["median_delta_mm"] for r in rows],
                yerr=errorbars(rows), marker="o", capsize=3,
                label=f"median, {rows[0]['repetitions']} repetition(s) (bars: min..max)")
    ax.axhline(7.5, color="grey", linestyle="--", linewidth=1, label="paper: at most 7.5 mm")
    ax.plot([500, 2500], [5.0, 7.5], "x", color="grey", markersize=9,
            label="paper: 5 mm at 0.5 m, ≤ 7.5 mm at 2.5 m")
    ax.set_xlabel("mean distance of the hand from the camera (mm)")
    ax.set_ylabel("median error Δ (mm)")
    ax.set_title("Error vs distance (cf. paper Fig. 2b)\n" + subtitle(rows), fontsize=10)
    ax.legend(loc="lower right")
    ax.set_ylim(0, max(8.5, 1.15 * max(r["max_delta_mm"] for r in rows)))


def plot_noise(rows, axes):
    both = [r for r in rows if r["depth_noise_mm"] > 0 and r["skin_flip_fraction"] > 0]
    reps = rows[0]["repetitions"]
    panels = (
        (axes[0], "depth_noise_mm", [r for r in rows if r["skin_flip_fraction"] == 0],
         "σ of the Gaussian depth noise (mm)", "no skin noise", 1.0),
        (axes[1], "skin_flip_fraction", [r for r in rows if r["depth_noise_mm"] == 0],
         "pixels with a flipped skin label (% of the image)", "no depth noise", 100.0),
    )
    for ax, key, mine, xlabel, other, scale in panels:
        mine = sorted(mine, key=lambda r: r[key])
        if mine:
            ax.errorbar([r[key] * scale for r in mine], [r["median_delta_mm"] for r in mine],
                        yerr=errorbars(mine), marker="o", capsize=3,
                        label=f"{other}, {reps} repetition(s)")
        for r in both:
            ax.errorbar([r[key] * scale], [r["median_delta_mm"]], yerr=errorbars([r]), marker="s",
                        color="C3", capsize=3, linestyle="none",
                        label=(f"both: σ {r['depth_noise_mm']:g} mm and "
                               f"{100 * r['skin_flip_fraction']:g} % flipped"))
        ax.axhspan(5, 25, color="grey", alpha=0.12, label="paper: 5–25 mm under heavy noise")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("median error Δ (mm)")
        ax.legend(fontsize=8)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Error vs depth noise", fontsize=10)
    axes[1].set_title("Error vs skin-label noise", fontsize=10)


def plot_viewpoint(rows, ax):
    rows = sorted(rows, key=lambda r: int(r["viewpoint"]))
    x = range(len(rows))
    ax.bar(x, [r["median_delta_mm"] for r in rows], yerr=errorbars(rows), capsize=3,
           color="C0", label=f"median, {rows[0]['repetitions']} repetition(s) (bars: min..max)")
    ax.set_xticks(list(x))
    ax.set_xticklabels([f"{r['viewpoint']}\naz {r['azimuth_deg']:g}°\nel {r['elevation_deg']:g}°"
                        for r in rows], fontsize=8)
    ax.set_xlabel("camera placement on the hemisphere (SequenceOptions::paperViewpoints)")
    ax.set_ylabel("median error Δ (mm)")
    ax.set_title("Error vs viewpoint (cf. paper Fig. 2d)\n" + subtitle(rows), fontsize=10)
    ax.set_ylim(0, 1.3 * max(r["max_delta_mm"] for r in rows))
    ax.legend(loc="upper center")


def plot_init(histogram_csv, png):
    """Fig. 4: the histogram of single-frame estimation errors (DIR/init_histogram.csv)."""
    with open(histogram_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{histogram_csv}: no rows")
    starts = [float(r["bin_start_mm"]) for r in rows]
    fractions = [float(r["fraction"]) for r in rows]
    width = starts[1] - starts[0]
    within = sum(f for s, f in zip(starts, fractions) if s + width <= 40.0 + 1e-9)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.bar([s + width / 2 for s in starts], fractions, width=0.9 * width, color="C0",
           label=f"libhandtrack: {100 * within:.1f} % within 40 mm")
    ax.axvline(40.0, color="C3", linestyle="--", label="40 mm (paper: 74 % within)")
    ax.set_xlabel("mean keypoint error of the estimate (mm; last bar: 200 mm and beyond)")
    ax.set_ylabel("fraction of estimates")
    ax.set_title("Single-frame pose estimation from no prior (cf. paper Fig. 4)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)


SCENE_SERIES = (("colour_depth", "colour + depth (combined)", "C0"),
                ("depth_only", "depth only", "C1"),
                ("skin", "skin (paper)", "C2"))


def plot_scene(summary_csv, png):
    """The scene experiment: median Delta per scene row and series, one panel per distance."""
    with open(summary_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{summary_csv}: no rows")
    cells = []
    for r in rows:
        name = f"{r['cell']}, skin (paper)" if r["series"] == "skin" else r["cell"]
        if name not in cells:  # one row per cell, whatever the number of distances
            cells.append(name)
    distances = sorted({float(r["distance_mm"]) for r in rows})
    fig, axes = plt.subplots(1, len(distances), figsize=(4.2 * len(distances) + 1.5, 0.42 * len(cells) + 2.2),
                             sharey=True, squeeze=False)
    height = 0.38
    for ax, d in zip(axes[0], distances):
        mine = [r for r in rows if float(r["distance_mm"]) == d]
        for k, (series, label, colour) in enumerate(SCENE_SERIES):
            ys, med, err, notes, p90s = [], [], [], [], []
            for r in mine:
                if r["series"] != series:
                    continue
                name = f"{r['cell']}, skin (paper)" if series == "skin" else r["cell"]
                m = float(r["median_delta_mm"]) if r["median_delta_mm"] != "nan" else float("nan")
                p90 = float(r["p90_delta_mm"]) if r["p90_delta_mm"] != "nan" else m
                offset = 0.0 if series == "skin" else (k - 0.5) * height
                ys.append(cells.index(name) + offset)
                med.append(m)
                err.append(max(0.0, p90 - m))
                p90s.append(p90)
                notes.append(f"{float(r['found_pct']):.0f}/{float(r['tracking_pct']):.0f}%")
            if not ys:
                continue
            ax.barh(ys, med, height=height, color=colour, label=label,
                    xerr=[[0] * len(err), err], capsize=2, error_kw={"elinewidth": 0.8})
            for y, m, note in zip(ys, med, notes):
                if m == m and series != "depth_only":  # one label per row pair
                    ax.text(max(m, p90s[len(p90s) - len(ys) + ys.index(y)]) * 1.15, y + (0.5 * height if series == "colour_depth" else 0), note, va="center", fontsize=6, color="dimgrey")
        ax.axvline(8.0, color="C0", linestyle="--", linewidth=0.8, label="goal colour + depth: 8 mm")
        ax.axvline(10.0, color="C1", linestyle=":", linewidth=0.8, label="goal depth only: 10 mm")
        ax.set_xscale("log")
        ax.set_xlabel("median Δ (mm; whisker: p90)")
        ax.set_title(f"hand at {d:g} mm", fontsize=10)
        ax.grid(True, axis="x", alpha=0.3)
    axes[0][0].set_yticks(range(len(cells)))
    axes[0][0].set_yticklabels([c.replace("_", " ") for c in cells], fontsize=8)
    axes[0][0].invert_yaxis()
    handles, labels = axes[0][-1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7)
    r0 = rows[0]
    fig.suptitle(f"Realistic synthetic scenes: {r0['frames']} frames x {r0['repetitions']} "
                 f"repetition(s), {r0['particles']} x {r0['generations']}\nlabels: % frames with "
                 "a hand found / % in state tracking", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(png, dpi=110)


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in EXPERIMENTS:
        raise SystemExit(__doc__)
    summary, png, experiment = sys.argv[1:]
    if experiment == "init":
        plot_init(summary, png)
        return
    if experiment == "scene":
        plot_scene(summary, png)
        return
    rows = read_rows(summary)
    if experiment == "noise":
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
        plot_noise(rows, axes)
        fig.suptitle("Error vs observation noise (cf. paper Fig. 2c): "
                     + subtitle(rows) + ", 500 mm", fontsize=10)
    else:
        fig, ax = plt.subplots(figsize=(7, 4.8))
        {"budget": plot_budget, "distance": plot_distance,
         "viewpoint": plot_viewpoint}[experiment](rows, ax)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main()
