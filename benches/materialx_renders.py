#!/usr/bin/env python3
"""Patina's base colour beside MaterialX's, for the side-by-side pictures in
docs/materialx.md: each graph is exported with `patina export --preset materialx` in hybrid
and (where every node has a counterpart) procedural mode, its material's base colour baked
by MaterialX's own GLSL texture baker (`MaterialX.PyMaterialXRenderGlsl.TextureBaker`,
which needs an OpenGL context: run under Xvfb with Mesa), and compared with Patina's bake
of the same size: the mean and largest difference in 8-bit sRGB levels.

    DISPLAY=:7 python3 benches/materialx_renders.py target/release/patina OUT_DIR fbm checker wood ...
"""
import os
import subprocess
import sys
import tempfile

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import MaterialX as mx  # noqa: E402
import MaterialX.PyMaterialXRender as mx_render  # noqa: E402
import MaterialX.PyMaterialXRenderGlsl as mx_glsl  # noqa: E402

SIZE = 256


def to_srgb8(linear):
    c = np.clip(linear, 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return np.round(s * 255.0)


def materialx_base_color(mtlx, out_dir):
    """The base colour of the material in `mtlx`, baked by MaterialX, as linear RGB."""
    doc = mx.createDocument()
    mx.readFromXmlFile(doc, mtlx)
    search = mx.getDefaultDataSearchPath()
    search.append(mx.FilePath(os.path.dirname(mtlx)))
    stdlib = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), stdlib)
    doc.importLibrary(stdlib)
    baker = mx_glsl.TextureBaker.create(SIZE, SIZE, mx_render.BaseType.FLOAT)
    baker.setOutputImagePath(mx.FilePath(out_dir))
    baker.setHashImageNames(False)
    baker.bakeAllMaterials(doc, search, mx.FilePath(os.path.join(out_dir, "baked.mtlx")))
    names = [f for f in os.listdir(out_dir) if f.endswith("base_color.hdr")]
    if not names:
        sys.exit(f"{mtlx}: MaterialX baked no base colour")
    return cv2.imread(os.path.join(out_dir, names[0]), cv2.IMREAD_UNCHANGED)[:, :, ::-1]


def main():
    patina, out = sys.argv[1], sys.argv[2]
    graphs = sys.argv[3:]
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp()
    print("| graph | hybrid: mean / largest difference | procedural: mean / largest difference |")
    print("|---|---|---|")
    for g in graphs:
        png = os.path.join(work, f"{g}.png")
        subprocess.run([patina, "bake", f"graphs/{g}.ron", "--size", str(SIZE), "--bits", "16", "-o", png],
                       check=True, capture_output=True)
        # Patina's base colour file is sRGB-encoded already.
        ours = np.round(cv2.imread(png, cv2.IMREAD_UNCHANGED)[:, :, 2::-1].astype(np.float64) / 65535.0 * 255.0)
        row, cells = [ours], []
        for mode in ["hybrid", "procedural"]:
            folder = os.path.join(work, mode, g)
            done = subprocess.run([patina, "export", f"graphs/{g}.ron", "--preset", "materialx", "--materialx", mode,
                                   "--size", str(SIZE), "-o", folder], capture_output=True, text=True)
            if done.returncode != 0:
                cells.append("refused: " + done.stderr.strip().split("\n")[-1].replace("error: ", ""))
                row.append(np.full_like(ours, 128.0))
                continue
            baked = os.path.join(work, mode, g + "_mx")
            os.makedirs(baked, exist_ok=True)
            theirs = to_srgb8(materialx_base_color(os.path.join(folder, f"{g}.mtlx"), baked))
            diff = np.abs(theirs - ours)
            cells.append(f"{diff.mean():.2f} / {diff.max():.0f} levels")
            row.append(theirs)
        print(f"| {g} | {cells[0]} | {cells[1]} |")
        picture = np.concatenate([np.pad(r, ((4, 4), (4, 4), (0, 0)), constant_values=255) for r in row], axis=1)
        cv2.imwrite(os.path.join(out, f"{g}.jpg"), picture[:, :, ::-1].astype(np.uint8), [cv2.IMWRITE_JPEG_QUALITY, 90])


if __name__ == "__main__":
    main()
