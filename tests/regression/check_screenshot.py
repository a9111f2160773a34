# SPDX-License-Identifier: Apache-2.0
"""Pixel statistics of a scripts/paraview_run.py screenshot (for
tests/regression/paraview_script_test.cpp).

    pvpython tests/regression/check_screenshot.py FILE.png

Prints one JSON object: width, height, colours (distinct RGB values in the whole image) and, over
the scene below the top band (title and colour bar, the top quarter), the fractions of its pixels
that are background (white), grey (walls: R = G = B within 12, between 40 and 225) and coloured
(pellets: max - min channel > 60). Runs under pvpython (VTK and NumPy) or any Python with VTK.
"""
import json
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader


def stats(path):
    reader = vtkPNGReader()
    if not reader.CanReadFile(path):
        raise SystemExit("check_screenshot.py: %s is not a PNG" % path)
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    px = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(int)
    colours = len(np.unique(px.reshape(-1, 3), axis=0))
    scene = px[: int(0.75 * h)]  # VTK's rows run bottom-up: the top quarter is the last rows
    hi, lo = scene.max(axis=2), scene.min(axis=2)
    n = float(hi.size)
    background = (lo >= 250).sum() / n
    grey = ((hi - lo <= 12) & (lo >= 40) & (hi <= 225)).sum() / n
    coloured = ((hi - lo) > 60).sum() / n
    return {"width": w, "height": h, "colours": colours, "background": background, "grey": grey,
            "coloured": coloured}


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: check_screenshot.py FILE.png")
    print(json.dumps(stats(sys.argv[1])))
