#!/usr/bin/env python3
"""Checks the MaterialX documents `patina export --preset materialx` writes, with the
MaterialX library itself (the `materialx` package): each loads with the standard data
libraries, `validate()` passes, every file it reads exists beside it, and the GLSL
generator makes a shader of its material. Exits 1 naming each document that fails.

    python3 .ci/validate-mtlx.py DIR/*.mtlx
"""
import os
import sys

import MaterialX as mx
import MaterialX.PyMaterialXGenGlsl as mx_gen_glsl
import MaterialX.PyMaterialXGenShader as mx_gen_shader


def libraries():
    search = mx.getDefaultDataSearchPath()
    stdlib = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, stdlib)
    return stdlib, search


def check(path, stdlib, search):
    """What is wrong with the document at `path`, or None."""
    doc = mx.createDocument()
    try:
        mx.readFromXmlFile(doc, path)
    except mx.Exception as e:
        return f"does not load: {e}"
    # The document's own file inputs, before the libraries are imported into it (a
    # definition's default is no file: each instance sets its own, checked here too).
    folder = os.path.dirname(path)
    for element in doc.traverseTree():
        reads_definition = element.isA(mx.Input) and (element.getParent().isA(mx.NodeDef) or element.getInterfaceName())
        if element.isA(mx.Input) and element.getType() == "filename" and not reads_definition:
            if not os.path.isfile(os.path.join(folder, element.getValueString())):
                return f"{element.getNamePath()}: no file {element.getValueString()}"
    doc.importLibrary(stdlib)
    valid, message = doc.validate()
    if not valid:
        return f"invalid: {message.strip()}"
    materials = [n for n in doc.getMaterialNodes()]
    if not materials:
        return "no material"
    generator = mx_gen_glsl.GlslShaderGenerator.create()
    context = mx_gen_shader.GenContext(generator)
    context.registerSourceCodeSearchPath(search)
    for material in materials:
        try:
            shader = generator.generate(material.getName(), material, context)
        except mx.Exception as e:
            return f"{material.getName()}: GLSL generation failed: {e}"
        if not shader or not shader.getSourceCode(mx_gen_shader.PIXEL_STAGE):
            return f"{material.getName()}: GLSL generation gave no pixel shader"
    return None


def main():
    paths = sys.argv[1:]
    if not paths:
        sys.exit("usage: validate-mtlx.py FILE.mtlx ...")
    stdlib, search = libraries()
    failed = 0
    for path in paths:
        problem = check(path, stdlib, search)
        if problem:
            failed += 1
            print(f"{path}: {problem}")
    print(f"MaterialX {mx.getVersionString()}: {len(paths) - failed} of {len(paths)} documents valid, with GLSL")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
