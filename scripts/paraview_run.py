# SPDX-License-Identifier: Apache-2.0
"""Show a pelletdem run folder in ParaView: the pellets as spheres of their real diameter,
coloured by size, the walls (rolls, belt, plates) in grey, seen from the side across the screen
(looking along the roll axes, +y, with the deck running downhill to the right).

Headless, to a PNG (Debian's ParaView renders through X, so give it a virtual display):

    xvfb-run -a -s "-screen 0 1920x1080x24" \\
        pvpython scripts/paraview_run.py out/quickstart --screenshot quickstart.png

Options: --time T (the frame nearest T seconds) or --last (the default), --colour diameter_mm
(the default) or category (fines / product / coarse by the screen's thresholds),
--resolution 1600x900, --xrange X0 X1 (frame only that stretch of world x, in m), --show-guides
(draw the planes the camera looks through: side guides, the symmetry wall; hidden by default).
Without --screenshot, pvpython opens an interactive window (needs a display).

In the ParaView GUI: `PDEM_RUN=out/quickstart paraview --script=scripts/paraview_run.py`, or
set PDEM_RUN and run this file from View > Python Shell > Run Script. PDEM_COLOUR, PDEM_TIME and
PDEM_SCREENSHOT stand in for the options there; once the file has run in the shell,
show("out/quickstart", colour="category") shows any run folder.

The run folder holds particles.pvd and walls.pvd (written with [output] vtk_interval > 0; see
src/io/vtk_writer.hpp). World axes of a screen: x horizontal, downhill along the deck; y across
the screen (the roll axes); z up.
"""
import argparse
import json
import math
import os
import sys

import paraview
from paraview.simple import (
    Calculator,
    ColorBy,
    ExtractSurface,
    FeatureEdges,
    GenerateSurfaceNormals,
    GetActiveViewOrCreate,
    GetAnimationScene,
    GetColorTransferFunction,
    GetScalarBar,
    Glyph,
    Interact,
    PVDReader,
    Render,
    SaveScreenshot,
    SetActiveSource,
    Show,
    Text,
    Threshold,
)

# Colours of the size categories (the writer's `category` array: -1 no screen thresholds,
# 0 fines, 1 product, 2 coarse).
CATEGORY_COLOURS = {
    -1: (0.55, 0.55, 0.55),
    0: (0.90, 0.45, 0.10),  # fines: orange
    1: (0.20, 0.60, 0.30),  # product: green
    2: (0.25, 0.35, 0.80),  # coarse: blue
}
WALL_GREY = (0.62, 0.62, 0.64)
WALL_EDGE = (0.35, 0.35, 0.37)
BACKGROUND = (1.0, 1.0, 1.0)
INK = (0.1, 0.1, 0.1)


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="paraview_run.py",
        description="Show a pelletdem run folder (particles.pvd, walls.pvd) in ParaView.",
    )
    p.add_argument("run_dir", nargs="?", default=os.environ.get("PDEM_RUN"),
                   help="run folder (or its particles.pvd); default $PDEM_RUN")
    p.add_argument("--screenshot", metavar="FILE.png", default=os.environ.get("PDEM_SCREENSHOT"),
                   help="save the view to this PNG")
    when = p.add_mutually_exclusive_group()
    when.add_argument("--time", type=float, metavar="T",
                      default=float(os.environ["PDEM_TIME"]) if os.environ.get("PDEM_TIME")
                      else None, help="show the frame nearest T seconds")
    when.add_argument("--last", action="store_true", help="show the last frame (the default)")
    p.add_argument("--colour", "--color", dest="colour", choices=["diameter_mm", "category"],
                   default=os.environ.get("PDEM_COLOUR", "diameter_mm"),
                   help="colour the pellets by diameter (default) or size category")
    p.add_argument("--resolution", metavar="WxH", default="1600x900",
                   help="screenshot size in pixels (default 1600x900)")
    p.add_argument("--xrange", nargs=2, type=float, metavar=("X0", "X1"),
                   help="frame only world x in [X0, X1] (m), e.g. a close-up of the feed end")
    p.add_argument("--show-guides", action="store_true",
                   help="also draw the planes facing the camera (side guides, symmetry wall)")
    args = p.parse_args(argv)
    if not args.run_dir:
        p.error("give the run folder (or set PDEM_RUN)")
    try:
        w, h = (int(v) for v in args.resolution.lower().split("x"))
        if w < 16 or h < 16:
            raise ValueError
    except ValueError:
        p.error("--resolution must look like 1600x900")
    args.size = [w, h]
    if args.colour not in ("diameter_mm", "category"):
        p.error("--colour must be diameter_mm or category")
    return args


def run_paths(run_dir):
    """(folder, particles.pvd, walls.pvd or None) of a run folder or of a .pvd in it."""
    d = os.path.abspath(run_dir)
    if os.path.isfile(d):
        d = os.path.dirname(d)
    particles = os.path.join(d, "particles.pvd")
    if not os.path.isfile(particles):
        raise SystemExit(
            "paraview_run.py: no particles.pvd in %s (run with [output] vtk_interval > 0)" % d)
    walls = os.path.join(d, "walls.pvd")
    return d, particles, walls if os.path.isfile(walls) else None


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def pick_time(times, wanted):
    """The frame time nearest `wanted` (None: the last)."""
    if not times:
        return 0.0
    if wanted is None:
        return times[-1]
    return min(times, key=lambda t: abs(t - wanted))


def particle_display(view, particles, n_particles):
    """Spheres of the real diameter: a unit-diameter sphere glyph scaled by 2 x radius."""
    glyph = Glyph(registrationName="pellets", Input=particles, GlyphType="Sphere")
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0
    glyph.GlyphMode = "All Points"
    # Fewer facets for big runs (a full screen holds 10^5 pellets).
    res = 16 if n_particles < 30000 else (10 if n_particles < 150000 else 6)
    glyph.GlyphType.Radius = 0.5
    glyph.GlyphType.ThetaResolution = res
    glyph.GlyphType.PhiResolution = max(4, res * 3 // 4)
    disp = Show(glyph, view)
    disp.Specular = 0.3
    return glyph, disp


def colour_by_diameter(view, disp, lo, hi, size):
    ColorBy(disp, ("POINTS", "diameter_mm"))
    lut = GetColorTransferFunction("diameter_mm")
    try:
        lut.ApplyPreset("Turbo", True)
    except Exception:  # noqa: BLE001 (presets differ between ParaView versions)
        lut.ApplyPreset("Viridis (matplotlib)", True)
    if hi <= lo:
        hi = lo + 1.0
    lut.RescaleTransferFunction(lo, hi)
    lut.AutomaticRescaleRangeMode = "Never"
    bar = GetScalarBar(lut, view)
    bar.Title = "diameter (mm)"
    bar.ComponentTitle = ""
    style_bar(bar, size)
    disp.SetScalarBarVisibility(view, True)


def colour_by_category(view, disp, screen, has_unclassified, size):
    ColorBy(disp, ("POINTS", "category"))
    lut = GetColorTransferFunction("category")
    lut.InterpretValuesAsCategories = 1
    lo, hi = screen.get("fines_below_mm"), screen.get("coarse_above_mm")
    names = {
        -1: "no size category",
        0: "fines" + (" < %g mm" % lo if lo is not None else ""),
        1: "product" + (" %g-%g mm" % (lo, hi) if lo is not None and hi is not None else ""),
        2: "coarse" + (" > %g mm" % hi if hi is not None else ""),
    }
    annotations, colours = [], []
    values = (0, 1, 2, -1) if has_unclassified else (0, 1, 2)
    for value in values:
        annotations += [str(value), names[value]]
        colours += list(CATEGORY_COLOURS[value])
    lut.Annotations = annotations
    lut.IndexedColors = colours
    bar = GetScalarBar(lut, view)
    bar.Title = "size category"
    bar.ComponentTitle = ""
    style_bar(bar, size)
    disp.SetScalarBarVisibility(view, True)


def ui_scale(size):
    """Font and legend scale: 1 at 1600 x 900."""
    return min(size[0] / 1600.0, size[1] / 900.0)


# Height of the band at the top kept for the title and the colour bar, in pixels at ui scale 1.
TOP_BAND_PX = 170.0


def style_bar(bar, size):
    ui = ui_scale(size)
    bar.TitleColor = list(INK)
    bar.LabelColor = list(INK)
    bar.TitleFontSize = max(8, int(round(18 * ui)))
    bar.LabelFontSize = max(7, int(round(16 * ui)))
    bar.ScalarBarThickness = max(6, int(round(16 * ui)))
    bar.WindowLocation = "Any Location"
    bar.Orientation = "Horizontal"
    bar.Position = [0.62, 1.0 - 125.0 * ui / size[1]]
    bar.ScalarBarLength = 0.33
    bar.RangeLabelFormat = "%.0f"


def show_plain(source, view, colour):
    """Shows `source` in one flat colour (no array colouring); returns its display."""
    disp = Show(source, view)
    ColorBy(disp, None)
    disp.AmbientColor = list(colour)
    disp.DiffuseColor = list(colour)
    return disp


def wall_display(view, walls, show_guides):
    """The walls in grey; the planes the camera looks through (normal along y) left out."""
    # Normals split at sharp edges: the rolls' end caps shade flat, as discs, not as spheres.
    normals = GenerateSurfaceNormals(registrationName="wall_normals", Input=walls)
    normals.ComputeCellNormals = 1
    normals.Splitting = 1
    normals.FeatureAngle = 30.0
    normals.Consistency = 0
    facing = Calculator(registrationName="wall_facing", Input=normals)
    facing.AttributeType = "Cell Data"
    facing.ResultArrayName = "facing_camera"
    facing.Function = "abs(Normals_Y) * (wall_kind == 0)"

    def part(name, lower, upper):
        keep = Threshold(registrationName=name, Input=facing)
        keep.Scalars = ["CELLS", "facing_camera"]
        keep.LowerThreshold = lower
        keep.UpperThreshold = upper
        try:
            keep.ThresholdMethod = "Between"
        except AttributeError:  # ParaView < 5.10: the range above is all there is
            pass
        return ExtractSurface(registrationName=name + "_surface", Input=keep)

    shown = part("walls_shown", -1.0, 0.5)
    if show_guides:  # see-through, so that they do not hide the deck
        guides = part("walls_facing_camera", 0.5, 2.0)
        show_plain(guides, view, WALL_GREY).Opacity = 0.15
    disp = show_plain(shown, view, WALL_GREY)
    disp.Specular = 0.2
    # Outlines: the belt and the plates are flat rectangles seen edge-on from the side, which a
    # surface alone does not draw; their edges (and the rolls' rims) do.
    edges = FeatureEdges(registrationName="wall_edges", Input=shown)
    edges.BoundaryEdges = 1
    edges.FeatureEdges = 1
    edges.FeatureAngle = 45.0
    edges.NonManifoldEdges = 0
    edges.ManifoldEdges = 0
    show_plain(edges, view, WALL_EDGE).LineWidth = 2.0
    return shown, disp


def union_bounds(boxes):
    boxes = [b for b in boxes if b and b[0] <= b[1]]
    if not boxes:
        return [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0]
    return [f(b[k] for b in boxes) for k, f in zip(range(6), [min, max] * 3)]


def bounds_within_x(sources, x0, x1, fallback):
    """The bounds of the points of these sources' outputs with x in [x0, x1] (fallback: none)."""
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy

    lo, hi = None, None
    for src in sources:
        data = servermanager.Fetch(src)
        pts = data.GetPoints() if data is not None and hasattr(data, "GetPoints") else None
        if pts is None or pts.GetNumberOfPoints() == 0:
            continue
        xyz = vtk_to_numpy(pts.GetData())
        xyz = xyz[(xyz[:, 0] >= x0) & (xyz[:, 0] <= x1)]
        if len(xyz) == 0:
            continue
        a, b = xyz.min(axis=0), xyz.max(axis=0)
        lo = a if lo is None else [min(u, v) for u, v in zip(lo, a)]
        hi = b if hi is None else [max(u, v) for u, v in zip(hi, b)]
    if lo is None:
        return fallback
    return [x0, x1, float(lo[1]), float(hi[1]), float(lo[2]), float(hi[2])]


def side_camera(view, bounds, size, xrange=None):
    """Parallel projection from -y looking +y (x to the right, z up), fitted to the bounds in x
    and z with a small margin, and room above for the title and the colour bar."""
    x0, x1, y0, y1, z0, z1 = bounds
    if xrange:
        x0, x1 = min(xrange), max(xrange)
    cx, cy, cz = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)
    aspect = size[0] / float(size[1])
    half_w = 0.5 * max(x1 - x0, 1e-3) * 1.04
    half_h = 0.5 * max(z1 - z0, 1e-3) * 1.06
    # The scene goes below the top band (title, colour bar), a fraction f of the height: the view
    # spans 2 * scale vertically, the scene (1 - f) of it, centred there.
    f = min(0.4, TOP_BAND_PX * ui_scale(size) / size[1])
    scale = max(half_h / (1.0 - f), half_w / aspect)
    cz += f * scale
    dist = max(10.0 * scale, 2.0 * (y1 - y0) + 1.0)
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [cx, cy, cz]
    view.CameraPosition = [cx, cy - dist, cz]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelScale = scale
    view.CenterOfRotation = [cx, cy, cz]


def set_background(view):
    try:
        view.UseColorPaletteForBackground = 0  # ParaView >= 5.10
    except AttributeError:
        pass
    view.Background = list(BACKGROUND)
    try:
        view.BackgroundColorMode = "Single Color"
    except AttributeError:
        pass


def title_text(view, run_dir, run, time, n_particles, size):
    case = run.get("case") or os.path.basename(run_dir)
    line = "%s   t = %.2f s   %d pellets   (side view, looking along the roll axes)" % (
        case, time, n_particles)
    text = Text(registrationName="title", Text=line)
    disp = Show(text, view)
    disp.Color = list(INK)
    disp.FontSize = max(8, int(round(18 * ui_scale(size))))
    disp.WindowLocation = "Upper Left Corner"
    return text


def show_run(args, gui):
    run_dir, particles_pvd, walls_pvd = run_paths(args.run_dir)
    run = read_json(os.path.join(run_dir, "run.json"))
    screen = run.get("screen") or {}
    if not screen:
        th = read_json(os.path.join(run_dir, "kpis.json")).get("thresholds_mm") or {}
        pairs = (("fines_below_mm", th.get("fines_below")),
                 ("coarse_above_mm", th.get("coarse_above")))
        screen = {k: v for k, v in pairs if v is not None}

    view = GetActiveViewOrCreate("RenderView")
    if not gui:
        view.ViewSize = list(args.size)
    size = [int(v) for v in view.ViewSize]
    if min(size) < 16:  # a GUI view not laid out yet
        size = list(args.size)
    view.OrientationAxesVisibility = 1
    set_background(view)
    try:
        view.UseFXAA = 1
    except AttributeError:
        pass

    particles = PVDReader(registrationName="particles", FileName=particles_pvd)
    walls = PVDReader(registrationName="walls", FileName=walls_pvd) if walls_pvd else None
    times = list(particles.TimestepValues or [])
    t = pick_time(times, None if args.last else args.time)
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t
    view.ViewTime = t

    particles.UpdatePipeline(t)
    info = particles.GetDataInformation()
    n = info.GetNumberOfPoints()
    shown_walls = None
    if walls is not None:
        walls.UpdatePipeline(t)
    if walls is not None and walls.GetDataInformation().GetNumberOfCells() > 0:
        shown_walls, _ = wall_display(view, walls, args.show_guides)
        shown_walls.UpdatePipeline(t)
    if n > 0:
        glyph, disp = particle_display(view, particles, n)
        glyph.UpdatePipeline(t)
        if args.colour == "category":
            crange = particles.PointData["category"].GetRange() if "category" in \
                particles.PointData.keys() else (-1, -1)
            colour_by_category(view, disp, screen, crange[0] < 0, size)
        else:
            rng = particles.PointData["diameter_mm"].GetRange() if "diameter_mm" in \
                particles.PointData.keys() else (0.0, 1.0)
            colour_by_diameter(view, disp, math.floor(rng[0]), math.ceil(rng[1]), size)
        pellet_bounds = glyph.GetDataInformation().GetBounds()
    else:
        pellet_bounds = None
    title_text(view, run_dir, run, t, n, size)

    bounds = union_bounds([
        shown_walls.GetDataInformation().GetBounds() if shown_walls is not None else None,
        pellet_bounds,
    ])
    if args.xrange:
        sources = [s for s in (shown_walls, glyph if n > 0 else None) if s is not None]
        bounds = bounds_within_x(sources, min(args.xrange), max(args.xrange), bounds)
    Render(view)  # the first render resets the camera: fit it afterwards
    side_camera(view, bounds, size, args.xrange)
    SetActiveSource(particles)
    Render(view)
    return view


def main(argv, gui):
    args = parse_args(argv)
    view = show_run(args, gui)
    if args.screenshot:
        out = os.path.abspath(args.screenshot)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        res = [int(v) for v in view.ViewSize] if gui else list(args.size)
        SaveScreenshot(out, view, ImageResolution=res, CompressionLevel="9")
        print("paraview_run.py: wrote %s" % out)
    elif not gui:
        Interact(view)


def show(run_dir, screenshot=None, time=None, colour="diameter_mm", resolution="1600x900",
         xrange=None, show_guides=False):
    """For ParaView's Python shell, once this file has run there:
    show('out/quickstart', colour='category') shows another run folder."""
    argv = [run_dir, "--colour", colour, "--resolution", resolution]
    argv += ["--screenshot", screenshot] if screenshot else []
    argv += ["--time", str(time)] if time is not None else []
    argv += ["--xrange", str(xrange[0]), str(xrange[1])] if xrange else []
    argv += ["--show-guides"] if show_guides else []
    main(argv, gui=in_gui())


def in_gui():
    """True inside the ParaView GUI (its Python shell, paraview --script=...): there the embedded
    interpreter's sys.argv is [''] (and paraview.fromGUI is not always set)."""
    return bool(paraview.fromGUI) or not sys.argv or sys.argv[0] == ""


if in_gui():
    # No command line of our own in the GUI: the run folder from PDEM_RUN, options from the
    # PDEM_* variables; without PDEM_RUN, only show() is defined.
    if os.environ.get("PDEM_RUN"):
        main([], gui=True)
    else:
        print("paraview_run.py: set PDEM_RUN to a run folder, or call show('RUN_DIR')")
elif __name__ == "__main__":
    main(sys.argv[1:], gui=False)
