"""ParaView batch script of tools/paraview_snapshot (run by pvbatch, not directly).

Reads RUN_DIR/run.xmf (particles + wall meshes; docs/output.md), draws the particles as spheres of
their own radius (Glyph filter, sphere of diameter 1 scaled by 2 r), the walls as translucent
surfaces, colours the spheres by one point array with a colour bar naming the quantity and its
unit, and saves OUT_run.png; with RUN_DIR/fields.xmf also OUT_fields.png (a coarse-grained field).
Arguments: RUN_DIR OUT_PREFIX COLOUR TIME WIDTH HEIGHT (TIME < 0: the last snapshot).
"""
import os
import sys

from paraview.simple import (CellCenters, ColorBy, CreateView, GetColorTransferFunction, GetScalarBar, Glyph,
                             Render, ResetCamera, SaveScreenshot, Show, Text, XDMFReader)

# Unit and label of the point arrays screwdem writes (docs/output.md); vectors are shown by magnitude.
QUANTITIES = {
    "velocity": ("particle speed", "m/s"),
    "angular_velocity": ("particle angular speed", "rad/s"),
    "radius": ("radius r", "m"),
    "material": ("material index", "-"),
    "id": ("particle id", "-"),
    "force": ("force on the particle (magnitude)", "N"),
    "torque": ("torque on the particle (magnitude)", "N m"),
    "volume_fraction": ("volume fraction φ", "-"),
}


def blocks_of(path):
    """Names of the uniform grids of the first time of an XDMF file (particles, screw, barrel, ...)."""
    import re

    text = open(path).read()
    second = text.find("<Time ", text.find("<Time ") + 1)
    first = text[: second if second > 0 else len(text)]
    return list(dict.fromkeys(re.findall(r'<Grid Name="([^"]+)" GridType="Uniform"', first)))


def view_up(run):
    """Unit vector against gravity (case.toml of the run), z when the case has no gravity."""
    try:
        import tomllib

        g = tomllib.load(open(os.path.join(run, "case.toml"), "rb")).get("gravity")
        if g is None:
            for table in tomllib.load(open(os.path.join(run, "case.toml"), "rb")).values():
                if isinstance(table, dict) and "gravity" in table:
                    g = table["gravity"]
        n = sum(c * c for c in g) ** 0.5
        if n > 0:
            return [-c / n for c in g]
    except (OSError, TypeError, ValueError, ImportError):
        pass
    return [0.0, 0.0, 1.0]


def reader_of(path, names, k):
    """An XDMF reader of the grids `names` at time index k only. The xdmf2 reader names the grids
    of the k-th time "name[k]" (k > 0) and selects them through GridStatus; ExtractBlock on the
    whole collection finds them only at the first time."""
    r = XDMFReader(FileNames=[path])
    available = set(r.GetProperty("GridInfo")[::2]) or set(r.GridStatus)
    wanted = [n if k == 0 else f"{n}[{k}]" for n in names]
    r.GridStatus = [w for w in wanted if w in available]
    return r


def report(path):
    r = XDMFReader(FileNames=[path])
    r.UpdatePipeline()
    i = r.GetDataInformation()
    print(os.path.basename(path), "points", i.GetNumberOfPoints(), "cells", i.GetNumberOfCells(),
          "point arrays", list(r.PointData.keys()), "cell arrays", list(r.CellData.keys()))
    return r


def colour_bar(view, display, source, array, association, component_magnitude):
    label, unit = QUANTITIES.get(array, (array, "see docs/output.md"))
    ColorBy(display, (association, array, "Magnitude") if component_magnitude else (association, array))
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    lut = GetColorTransferFunction(array)
    data = (source.PointData if association == "POINTS" else source.CellData)[array]
    low, high = data.GetRange(-1 if component_magnitude else 0)
    if 0 <= low < 0.05 * high:
        lut.RescaleTransferFunction(0.0, high)  # a speed or fraction scale starts at 0, not at 1e-20
    bar = GetScalarBar(lut, view)
    bar.Title = f"{label} [{unit}]"
    bar.ComponentTitle = ""
    bar.TitleFontSize = 26
    bar.LabelFontSize = 22
    bar.TitleColor = bar.LabelColor = [0.05, 0.05, 0.05]
    bar.RangeLabelFormat = "%-#.3g"
    bar.ScalarBarLength = 0.5
    bar.WindowLocation = "Any Location"
    bar.Position = [0.88, 0.25]


def spacing(source):
    """Median distance from a point to its nearest neighbour (over up to 400 sampled points) [m]."""
    import numpy as np
    from paraview import servermanager
    from vtk.numpy_interface import dataset_adapter as dsa

    data = servermanager.Fetch(source)
    pts = []
    it = data.NewIterator() if data.IsA("vtkCompositeDataSet") else None
    if it is None:
        pts.append(dsa.WrapDataObject(data).Points)
    else:
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            pts.append(dsa.WrapDataObject(it.GetCurrentDataObject()).Points)
            it.GoToNextItem()
    p = np.unique(np.vstack([np.asarray(a) for a in pts if a is not None and len(a)]), axis=0)
    if len(p) < 2:
        return 1e-3
    sample = p[:: max(1, len(p) // 400)]
    d = np.sqrt(((sample[:, None, :] - p[None, :, :]) ** 2).sum(axis=2))
    d[d == 0] = np.inf
    return float(np.median(d.min(axis=1)))


def caption(view, text):
    t = Text(Text=text)
    d = Show(t, view)
    d.FontSize = 26
    d.Color = [0.05, 0.05, 0.05]
    d.WindowLocation = "Upper Left Corner"


def main(run, out, colour, when, width, height):
    r = report(os.path.join(run, "run.xmf"))
    times = list(r.TimestepValues) if hasattr(r.TimestepValues, "__len__") else [r.TimestepValues]
    print("time steps", len(times))
    k = len(times) - 1 if when < 0 else min(range(len(times)), key=lambda j: abs(times[j] - when))
    t = times[k]
    view = CreateView("RenderView")
    view.ViewSize = [width, height]
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 1
    view.ViewTime = t
    path = os.path.join(run, "run.xmf")
    names = blocks_of(path)
    particles = reader_of(path, ["particles"], k)
    particles.UpdatePipeline(t)
    walls = reader_of(path, [n for n in names if n not in ("particles", "contacts")], k)
    wd = Show(walls, view)
    wd.Opacity = 0.18
    wd.AmbientColor = wd.DiffuseColor = [0.55, 0.55, 0.6]
    ColorBy(wd, ("POINTS", None))
    glyph = Glyph(Input=particles, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0  # the glyph sphere has diameter 1: 2 r makes each sphere the particle's size
    glyph.GlyphMode = "All Points"
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 12
    glyph.UpdatePipeline(t)
    gd = Show(glyph, view)
    names = list(particles.PointData.keys())
    if colour not in names:
        raise SystemExit(f"paraview_snapshot: no point array '{colour}' in run.xmf (present: {', '.join(names)})")
    ncomp = particles.PointData[colour].GetNumberOfComponents()
    colour_bar(view, gd, particles, colour, "POINTS", ncomp > 1)
    count = particles.GetDataInformation().GetNumberOfPoints()
    caption(view, f"{os.path.basename(run)}: t = {t:.4g} s, {count} particles (spheres of their radius)")
    up = view_up(run)
    # Looking horizontally from the side (-y), raised by 30 degrees, gravity pointing down.
    side = [0.35, -1.0, 0.0] if abs(up[1]) < 0.9 else [0.35, 0.0, -1.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraPosition = [side[i] + 0.6 * up[i] for i in range(3)]
    view.CameraViewUp = up
    ResetCamera(view)
    view.GetActiveCamera().Zoom(1.15)
    Render(view)
    SaveScreenshot(out + "_run.png", view, ImageResolution=[width, height])
    print("wrote", out + "_run.png")
    fields = os.path.join(run, "fields.xmf")
    if os.path.exists(fields):
        g = report(fields)
        v2 = CreateView("RenderView")
        v2.ViewSize = [width, height]
        v2.Background = [1, 1, 1]
        try:
            v2.UseColorPaletteForBackground = 0
        except AttributeError:
            pass
        # Cell centres as spheres: a grid averaged over a full turn has flat cells that a surface
        # view does not show, its centres always are.
        centres = CellCenters(Input=g)
        centres.VertexCells = 1
        centres.UpdatePipeline()
        cells = max(1, g.GetDataInformation().GetNumberOfCells())
        import re

        grids = max(1, len(set(re.findall(r'<Grid Name="([^"]+)" GridType="Uniform"', open(fields).read()))))
        dots = Glyph(Input=centres, GlyphType="Sphere")
        dots.ScaleArray = ["POINTS", "No scale array"]
        dots.ScaleFactor = 0.8 * spacing(centres)  # spheres a little smaller than the cell spacing
        dots.GlyphMode = "All Points"
        dots.OrientationArray = ["POINTS", "No orientation array"]
        dots.UpdatePipeline()
        v2.ViewTime = t
        w2 = Show(walls, v2)  # the same wall meshes for orientation
        w2.Opacity = 0.18
        w2.AmbientColor = w2.DiffuseColor = [0.55, 0.55, 0.6]
        ColorBy(w2, ("POINTS", None))
        d2 = Show(dots, v2)
        if "volume_fraction" in centres.PointData.keys():
            colour_bar(v2, d2, centres, "volume_fraction", "POINTS", False)
        caption(v2, f"{os.path.basename(run)}: coarse-grained volume fraction at the cell centres "
                    f"({grids} grid(s) of fields.xmf, {cells} cells)")
        v2.CameraFocalPoint = [0.0, 0.0, 0.0]
        v2.CameraPosition = [side[i] + 0.6 * up[i] for i in range(3)]
        v2.CameraViewUp = up
        ResetCamera(v2)
        Render(v2)
        SaveScreenshot(out + "_fields.png", v2, ImageResolution=[width, height])
        print("wrote", out + "_fields.png")


if __name__ == "__main__":
    a = sys.argv[1:]
    main(a[0], a[1], a[2], float(a[3]), int(a[4]), int(a[5]))
    sys.stdout.flush()
    os._exit(0)  # pvbatch 5.11 aborts while tearing down extra views; everything is written by now
