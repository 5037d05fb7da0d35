"""Writes a bumpy uv sphere as an OBJ file (z up, uvs, smooth normals): the mesh the mesh
map benchmarks bake. `python3 benches/bumpy_sphere.py OUT.obj SEGMENTS [BUMPS]` gives about
2 * SEGMENTS^2 / 2 triangles (SEGMENTS 316: 100 thousand); BUMPS scales the bumps (0: a
plain sphere, the low mesh of a normal-map bake)."""

import math
import sys

out, segments = sys.argv[1], int(sys.argv[2])
bumps = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
rings = segments // 2


def point(i, j):
    theta = 2 * math.pi * i / segments
    phi = math.pi * (j / rings - 0.5)
    r = 1.0 + bumps * 0.12 * math.sin(7 * theta) * math.sin(5 * phi) + bumps * 0.05 * math.sin(23 * theta + 3 * phi)
    return (r * math.cos(phi) * math.cos(theta), r * math.cos(phi) * math.sin(theta), r * math.sin(phi))


with open(out, "w") as f:
    f.write(f"# bumpy sphere, {segments} x {rings}\n")
    for j in range(rings + 1):
        for i in range(segments + 1):
            x, y, z = point(i, j)
            f.write(f"v {x:.6f} {y:.6f} {z:.6f}\n")
    for j in range(rings + 1):
        for i in range(segments + 1):
            f.write(f"vt {i / segments:.6f} {j / rings:.6f}\n")
    # Smooth normals from the surface's own derivatives, so every baker shades it alike.
    for j in range(rings + 1):
        for i in range(segments + 1):
            e = 1e-3
            p0, pu, pv = point(i, j), point(i + e, j), point(i, j + e)
            du = [pu[k] - p0[k] for k in range(3)]
            dv = [pv[k] - p0[k] for k in range(3)]
            n = [du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2], du[0] * dv[1] - du[1] * dv[0]]
            length = math.sqrt(sum(c * c for c in n))
            if length < 1e-12:
                n, length = [0.0, 0.0, 1.0 if j > rings / 2 else -1.0], 1.0
            f.write(f"vn {n[0] / length:.6f} {n[1] / length:.6f} {n[2] / length:.6f}\n")
    row = segments + 1
    for j in range(rings):
        for i in range(segments):
            a = j * row + i + 1
            b, c, d = a + 1, a + row + 1, a + row
            f.write(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\nf {a}/{a}/{a} {c}/{c}/{c} {d}/{d}/{d}\n")
