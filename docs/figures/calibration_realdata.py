#!/usr/bin/python3
"""Draws docs/images/calibration_realdata.png: three of the real SR305 frames tracked with the
default model, the model calibrated on the eleven frames and the one calibrated with --thickness
(docs/calibration.md, "On the real frames"). Each frame's crop is centred on the default model's
tracked hand. Needs Debian's python3-matplotlib. From the repository root:

    R=../shared/realdata/sr305-20210326-231615 I=examples/data/sr305_intrinsics.json
    build/examples/handtrack_calibrate --input $R --intrinsics $I --frames 11 --output out/real/hand.json
    build/examples/handtrack_calibrate --input $R --intrinsics $I --frames 11 --thickness \\
        --output out/real/hand_thick.json
    build/examples/handtrack_track --input $R --intrinsics $I --init every --overlay \\
        --output out/real/track_default
    for m in hand hand_thick; do build/examples/handtrack_track --input $R --intrinsics $I \\
        --init every --overlay --hand-model out/real/$m.json --output out/real/track_$m; done
    /usr/bin/python3 docs/figures/calibration_realdata.py out/real examples/data/sr305_intrinsics.json \\
        docs/images/calibration_realdata.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

MODELS = [("default", "default model"), ("hand", "calibrated"),
          ("hand_thick", "calibrated, --thickness")]
FRAMES = [3, 6, 9]
CROP_W, CROP_H = 170, 190  # pixels of each 640 x 480 half of an overlay


def records(path):
    with open(path) as f:
        return [json.loads(line) for line in f]


def main(base, intrinsics_path, output):
    with open(intrinsics_path) as f:
        cam = json.load(f)
    width, height = cam["width"], cam["height"]
    default = records(f"{base}/track_default/track.jsonl")
    conf = {m: [r["confidence"] for r in records(f"{base}/track_{m}/track.jsonl")]
            for m, _ in MODELS}
    fig, axes = plt.subplots(len(FRAMES), 2 * len(MODELS), figsize=(13.2, 7.2))
    for row, frame in enumerate(FRAMES):
        p = default[frame]["pose"]
        u = cam["fx"] * p["position_x"] / p["position_z"] + cam["cx"]
        v = cam["fy"] * p["position_y"] / p["position_z"] + cam["cy"]
        x0 = int(max(0, min(width - CROP_W, u - CROP_W / 2)))
        y0 = int(max(0, min(height - CROP_H, v - 120)))
        for col, (model, label) in enumerate(MODELS):
            image = mpimg.imread(f"{base}/track_{model}/overlay_{frame:06d}.png")
            for half in range(2):  # the overlay, then the depth image with the outline
                ax = axes[row][2 * col + half]
                left = width * half + x0
                ax.imshow(image[y0:y0 + CROP_H, left:left + CROP_W])
                ax.set_xticks([])
                ax.set_yticks([])
                title = (f"{label}, frame {frame} ({conf[model][frame]:.2f})" if half == 0
                         else f"{label}, frame {frame}: depth, outline")
                ax.set_title(title, fontsize=7)
    plt.tight_layout()
    plt.savefig(output, dpi=80)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: calibration_realdata.py OUT_DIR INTRINSICS_JSON OUTPUT_PNG")
    main(sys.argv[1], sys.argv[2], sys.argv[3])
