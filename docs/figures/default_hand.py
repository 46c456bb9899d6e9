#!/usr/bin/python3
"""Makes docs/images/default_hand.png from the PPM that handtrack_demo writes.

Run from the repository root after the README's first Quick start command:
    /usr/bin/python3 docs/figures/default_hand.py out/hand_parts.ppm docs/images/default_hand.png
(Debian's python3-matplotlib; the python3 first on PATH may not see it.)
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ppm(path):
    data = open(path, "rb").read()
    magic, size, maxval, pixels = data.split(b"\n", 3)
    if magic != b"P6" or maxval != b"255":
        raise SystemExit(f"{path}: not an 8-bit binary PPM")
    w, h = map(int, size.split())
    return np.frombuffer(pixels, dtype=np.uint8, count=w * h * 3).reshape(h, w, 3)


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    img = read_ppm(sys.argv[1])
    rows = np.where(img.max(axis=(1, 2)) > 40)[0]
    cols = np.where(img.max(axis=(0, 2)) > 40)[0]
    pad = 20
    crop = img[max(rows[0] - pad, 0): rows[-1] + pad, max(cols[0] - pad, 0): cols[-1] + pad]
    plt.imsave(sys.argv[2], crop)


if __name__ == "__main__":
    main()
