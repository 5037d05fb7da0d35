#!/usr/bin/env python3
"""A whole job a user runs, Patina beside OpenCV as processes: read a 4096 x 4096 grey PNG
mask, take the exact distance to its shapes, write it as a 16-bit PNG.

    cargo build --release
    pip install opencv-python-headless
    python3 benches/picture_job.py [target/release/patina] [side]

Patina bakes `image -> distance -> height` (the distance measured to the mask's
anti-aliased edge, 0.05 of the texture mapping to 1); the OpenCV script is the ten lines a
person would write (imread, distanceTransform L2 precise, scale, imwrite), its
interpreter's start included. Both use every core. Prints the best wall time of 5 runs and
the peak resident memory of each, and the ratio.
"""
import os
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np

GRAPH = """(
    version: 2,
    nodes: {
        "mask": (type: "image", params: {"file": "mask.png", "interpretation": "data", "tile": false}),
        "dist": (type: "distance", params: {"max_distance": 0.05, "tileable": false}, inputs: {"mask": "mask.value"}),
        "out": (type: "output", inputs: {"height": "dist"}),
    },
)
"""

SCRIPT = """import sys, cv2, numpy as np
m = cv2.imread(sys.argv[1], cv2.IMREAD_GRAYSCALE)
d = cv2.distanceTransform((m < 128).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
h = np.minimum(d / (0.05 * m.shape[0]), 1.0)
cv2.imwrite(sys.argv[2], (h * 65535 + 0.5).astype(np.uint16))
"""


def mask(side):
    """Forty discs of random sizes, the same every run."""
    m = np.zeros((side, side), np.uint8)
    for i in range(40):
        rng = np.random.default_rng(i)
        cx, cy = (int(v) for v in rng.integers(0, side, 2))
        r = int(rng.integers(side // 80, side // 10))
        cv2.circle(m, (cx, cy), r, 255, -1)
    return m


def run(cmd, cwd):
    """Wall seconds and peak resident MiB of one run of `cmd`."""
    t = time.perf_counter()
    child = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - t
    if status != 0:
        sys.exit(f"{cmd[0]} failed ({status})")
    return wall, usage.ru_maxrss / 1024


def best(cmd, cwd, runs=5):
    results = [run(cmd, cwd) for _ in range(runs)]
    return min(r[0] for r in results), max(r[1] for r in results)


def main():
    patina = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "target/release/patina")
    side = int(sys.argv[2]) if len(sys.argv) > 2 else 4096
    with tempfile.TemporaryDirectory() as folder:
        cv2.imwrite(os.path.join(folder, "mask.png"), mask(side))
        with open(os.path.join(folder, "job.ron"), "w") as f:
            f.write(GRAPH)
        with open(os.path.join(folder, "job.py"), "w") as f:
            f.write(SCRIPT)
        ours = best([patina, "bake", "job.ron", "-o", "patina.png", "--size", str(side), "--bits", "16",
                     "--channel", "height"], folder)
        theirs = best([sys.executable, "job.py", "mask.png", "opencv.png"], folder)
    print(f"grey {side} PNG -> exact distance -> 16-bit PNG, best of 5, {os.cpu_count()} cores")
    print(f"  Patina  {ours[0]:6.2f} s  {ours[1]:7.0f} MiB")
    print(f"  OpenCV  {theirs[0]:6.2f} s  {theirs[1]:7.0f} MiB  (OpenCV {cv2.__version__}, Python start included)")
    print(f"  Patina / OpenCV: {ours[0] / theirs[0]:.2f}x the time, {ours[1] / theirs[1]:.2f}x the memory")


if __name__ == "__main__":
    main()
