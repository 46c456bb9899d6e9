#!/usr/bin/python3
"""Draws docs/images/calibration_handover.png: the hardest synthetic scene (the 0.8 hand with
every scene element) right after `handtrack_track --calibrate 120`, with the fit started from
the default model's last pose (top row, handtrack_track before session 16, e.g. commit 67977f4)
and from its own re-tracking of the 120 calibration frames (bottom row, today's)
(docs/calibration.md, "The hand-over after --calibrate"). Needs Debian's python3-matplotlib.
From the repository root, with BEFORE the older build's handtrack_track:

    build/examples/handtrack_demo --scene all --hand-scale 0.8 --frames 180 \\
        --output out/hard_demo --save-frames out/hard
    $BEFORE --input out/hard --calibrate 120 --overlay --overlay-every 5 --output out/handover_before
    build/examples/handtrack_track --input out/hard --calibrate 120 --overlay --overlay-every 5 \\
        --output out/handover_after
    /usr/bin/python3 docs/figures/calibration_handover.py out/handover_before out/handover_after \\
        docs/images/calibration_handover.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

FRAMES = [120, 125, 130, 140]
CROP = (slice(90, 330), slice(180, 400))  # rows, columns of the overlay's colour half


def main(before, after, output):
    rows = [(before, "the old model's last pose"), (after, "the fit's own re-tracking")]
    fig, axes = plt.subplots(len(rows), len(FRAMES), figsize=(2.3 * len(FRAMES), 5.4))
    for r, (folder, label) in enumerate(rows):
        with open(folder + "/track.jsonl") as f:
            records = [json.loads(line) for line in f]
        for c, frame in enumerate(FRAMES):
            image = mpimg.imread("%s/overlay_%06d.png" % (folder, frame))
            ax = axes[r, c]
            ax.imshow(image[CROP])
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title("frame %d (confidence %.2f)" % (frame, records[frame]["confidence"]),
                         fontsize=8)
        axes[r, 0].set_ylabel("start: " + label, fontsize=8)
    fig.suptitle("After --calibrate 120: the fit (0.789 x the default) tracking frames 120-140",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(output, dpi=90)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: calibration_handover.py BEFORE_DIR AFTER_DIR OUTPUT.png")
    main(*sys.argv[1:])
