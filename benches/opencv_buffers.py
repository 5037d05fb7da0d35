#!/usr/bin/env python3
"""OpenCV on the masks `cargo bench --bench buffers` writes (its first section prints the
folder): the same kernels, one thread, best of 3, in ns per texel, to set beside Patina's.

    pip install opencv-python-headless
    python3 benches/opencv_buffers.py /tmp/patina-bench-masks

Distance: cv2.distanceTransform, L2 with the precise mask (to the nearest zero texel: the
outside of the shape). Labelling: cv2.connectedComponents, 4-connected (labels only).
Blur: cv2.GaussianBlur on float32 at sigma 2, 20 and 200 (kernel size from sigma), with
the edge texels repeated, as Patina's non-tiling blur does.
"""
import glob
import os
import sys
import time

import cv2
import numpy as np


def best(work, runs=3):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        work()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "/tmp/patina-bench-masks"
    cv2.setNumThreads(1)
    files = sorted(glob.glob(os.path.join(folder, "*.png")))
    if not files:
        sys.exit(f"no masks in {folder}: run `cargo bench --bench buffers` first")
    print(f"OpenCV {cv2.__version__}, one thread, best of 3, ns per texel")
    for path in files:
        mask = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        n = mask.size
        ns = lambda s: s * 1e9 / n
        print(f" {os.path.basename(path)}")
        d = best(lambda: cv2.distanceTransform(mask, cv2.DIST_L2, cv2.DIST_MASK_PRECISE))
        print(f"  exact distance               {ns(d):8.2f} ns")
        c = best(lambda: cv2.connectedComponents(mask, connectivity=4))
        print(f"  connected components         {ns(c):8.2f} ns")
        if "disc" not in path:
            continue
        plane = (mask > 127).astype(np.float32)
        for sigma in (2.0, 20.0, 200.0):
            b = best(lambda: cv2.GaussianBlur(plane, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE))
            print(f"  gaussian blur sigma {sigma:<8} {ns(b):8.2f} ns")


if __name__ == "__main__":
    main()
