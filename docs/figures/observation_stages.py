#!/usr/bin/python3
"""Draws docs/images/observation_stages.png: the ObservationBuilder's stages on one frame.

    /usr/bin/python3 docs/figures/observation_stages.py HANDTRACK_SEGMENT RECORDING FRAME OUT.png

RECORDING is an image-pair folder (e.g. from `handtrack_demo --save-frames out/recording`).
The script copies frame FRAME into a one-frame folder with a distractor added (a second,
smaller skin-coloured region 0.6 m behind the hand, as a face or another person's arm would
be), runs handtrack_segment on it and puts the stages side by side: input colour, the skin
detector's mask (every skin region), the kept blob after dilation, the kept depth o_d, and the
stages picture with the ROI. Needs Debian's python3-matplotlib (with PIL).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402


def main():
    if len(sys.argv) != 5:
        raise SystemExit(__doc__)
    segment, recording, frame, out_png = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    work = tempfile.mkdtemp(prefix="handtrack_stages_")
    try:
        rec = os.path.join(work, "recording")
        os.makedirs(rec)
        shutil.copy(os.path.join(recording, "intrinsics.json"), rec)
        color = np.array(Image.open(os.path.join(recording, f"color_{frame:06d}.png")).convert("RGB"))
        depth = np.array(Image.open(os.path.join(recording, f"depth_{frame:06d}.png"))).astype(np.uint16)
        # The distractor: a skin-coloured ellipse at the upper left, 0.6 m behind the hand.
        h, w = depth.shape
        yy, xx = np.mgrid[0:h, 0:w]
        blob = ((xx - 90) / 45.0) ** 2 + ((yy - 110) / 60.0) ** 2 <= 1.0
        color[blob] = (205, 150, 120)
        hand_depth = np.median(depth[depth > 0]) if np.any(depth > 0) else 500
        depth[blob] = int(hand_depth + 600)
        Image.fromarray(color).save(os.path.join(rec, "color_000000.png"))
        Image.fromarray(depth).save(os.path.join(rec, "depth_000000.png"))
        out = os.path.join(work, "segment")
        subprocess.run([segment, "--input", rec, "--format", "pairs", "--output", out],
                       check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "segment.jsonl")) as f:
            info = json.loads(f.readline())
        skin = np.array(Image.open(os.path.join(out, "skin_000000.png")))
        kept_blob = np.array(Image.open(os.path.join(out, "blob_000000.png")))
        kept_depth = np.array(Image.open(os.path.join(out, "depth_000000.png"))).astype(float)
        stages = np.array(Image.open(os.path.join(out, "stages_000000.png")).convert("RGB"))

        fig, axes = plt.subplots(1, 5, figsize=(17, 3.6))
        panels = [
            (color, "1. colour + depth in", None),
            (skin, f"2. skin (hysteresis): {info['blobs']} regions", "gray"),
            (kept_blob, f"3. largest blob, dilated r = 5\n({info['blob_pixels']} px before)", "gray"),
            (np.where(kept_depth > 0, kept_depth, np.nan),
             f"4. o_d: depth within ±250 mm\nof {info['reference_depth_mm']:.0f} mm "
             f"({info['depth_pixels']} px)", "viridis"),
            (stages, "5. ROI {width}x{height} at ({x}, {y})".format(**info["roi"]), None),
        ]
        for ax, (image, title, cmap) in zip(axes, panels):
            ax.imshow(image, cmap=cmap, interpolation="nearest")
            ax.set_title(title, fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
        fig.suptitle("ObservationBuilder on a synthetic frame with a distractor skin region "
                     "0.6 m behind the hand (handtrack_segment)", fontsize=10)
        fig.tight_layout()
        fig.savefig(out_png, dpi=90)
    finally:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
