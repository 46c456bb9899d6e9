#!/usr/bin/python3
"""Plots handtrack_reproduce --experiment shape: the mean keypoint error of each hand tracked with
the default, the calibrated and the true model (median over the tracking runs).

    /usr/bin/python3 docs/figures/plot_shape.py DIR/shape.csv OUTPUT_PNG shape

handtrack_reproduce draws its own DIR/shape.png in-process (OpenCV, examples/reproduce_plots.cpp)
and does not run this script; run it by hand for a matplotlib drawing. Needs Debian's
python3-matplotlib.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODELS = ("default", "calibrated", "true")


def main():
    if len(sys.argv) != 4 or sys.argv[3] != "shape":
        raise SystemExit("usage: plot_shape.py SHAPE_CSV OUTPUT_PNG shape")
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{sys.argv[1]}: no rows")
    cases = []
    for r in rows:
        if r["case"] not in cases:
            cases.append(r["case"])
    fig, ax = plt.subplots(figsize=(10, 4.5))
    width = 0.27
    for m, model in enumerate(MODELS):
        values = []
        for c in cases:
            errs = sorted(float(r["mean_keypoint_mm"]) for r in rows
                          if r["case"] == c and r["model"] == model)
            values.append(errs[(len(errs) - 1) // 2])
        ax.bar([i + (m - 1) * width for i in range(len(cases))], values, width, label=model)
    ax.set_xticks(range(len(cases)))
    # With --scene every hand has a second case ("scale0.8+all"): slant the labels.
    ax.set_xticklabels(cases, rotation=30 if len(cases) > 8 else 0,
                       ha="right" if len(cases) > 8 else "center")
    ax.set_ylabel("mean keypoint error (mm)")
    runs = len({r["run"] for r in rows})
    ax.set_title("Hands of other shapes tracked with the default, the calibrated and the true model\n"
                 f"{rows[0]['frames']}-frame sequence, 64 x 25, median of {runs} run(s), "
                 "errors across models (21 keypoints)", fontsize=10)
    ax.legend()
    ax.set_ylim(bottom=0)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)


if __name__ == "__main__":
    main()
