"""The whole gel of a run, like the paper's Fig. 6C: the 1/8 model's last frame (or any frame)
mirrored across its three symmetry planes, the mesh warped by its displacement and the vessels
(already in the deformed configuration) drawn inside it. Run with ParaView's batch Python
(Debian's `paraview` package):

    pvbatch tools/full_gel_figure.py RUN --out gel.png [--frame N] [--colour displacement|J|phi]
                                         [--vessels angle|age|solid] [--size 1600x1000]
                                         [--view top|oblique]

On a machine without a display, run it under a virtual one: `xvfb-run -a pvbatch ...` (Debian's
`xvfb`); Debian's ParaView renders through X.

RUN is a run directory (mesh.pvd, vessels.pvd). The symmetry planes are the faces the run's
config.yaml declares `symmetry` (the presets put them at the max faces); a run without any is
drawn as it is. The script prints one JSON line to stdout: the frame's time, the arrays ParaView
read, and the bounds of the mirrored, warped mesh (a check that the mirror planes are right: the
full gel is symmetric about each plane), so a test can check what it drew.
"""
import argparse
import json
import os
import sys

from paraview import simple as pv

FACE_PLANE = {"x_min": "X Min", "x_max": "X Max", "y_min": "Y Min", "y_max": "Y Max",
              "z_min": "Z Min", "z_max": "Z Max"}


def symmetry_faces(run):
    """Faces of config.yaml's domain that are symmetry planes (the preset or the explicit map)."""
    import yaml  # python3-yaml: ParaView's Python is Debian's python3
    with open(os.path.join(run, "config.yaml")) as f:
        domain = (yaml.safe_load(f) or {}).get("domain", {})
    boundary = domain.get("boundary", "LAC")
    if isinstance(boundary, dict):
        return [face for face, kind in boundary.items() if kind == "symmetry"]
    return ["x_max", "y_max", "z_max"]  # every preset (LAC, SAC, UNC): symmetry at the max faces


def mirrored(source, faces):
    """Reflected across each face's plane: ParaView's Reflect takes the data's bounding-box
    planes, so a face set of a mesh file is mirrored when it has a box face's name."""
    for face in faces:
        if face not in FACE_PLANE:
            print(f"full_gel_figure: not mirrored across '{face}': only the box faces' planes (x_min ... z_max) "
                  "are known to this script", file=sys.stderr)
            continue
        source = pv.Reflect(Input=source, Plane=FACE_PLANE[face], CopyInput=1)
    return source


BAR_TITLE = {"displacement": "|u| (µm)", "J": "J = det F", "phi": "φ (vessel volume fraction)",
             "angle": "vessel angle to x (°)", "age": "segment age (days)"}


def scalar_bar(view, array, title, preset, position):
    lut = pv.GetColorTransferFunction(array)
    lut.ApplyPreset(preset, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title, bar.ComponentTitle = title, ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.WindowLocation = "Any Location"
    bar.Position = position
    bar.Visibility = 1
    return lut


def show_gel(gel, view, colour):
    """The deformed gel as a translucent surface with its element edges, coloured by `colour`."""
    d = pv.Show(gel, view)
    d.SetRepresentationType("Surface With Edges")
    d.EdgeColor = [0.35, 0.35, 0.35]
    d.Opacity = 0.45
    if colour == "displacement":
        pv.ColorBy(d, ("POINTS", "displacement", "Magnitude"))
    else:
        pv.ColorBy(d, ("CELLS", "phi") if colour == "phi" else ("POINTS", "J"))
    scalar_bar(view, "displacement" if colour == "displacement" else colour, BAR_TITLE[colour],
               "Grayscale", [0.92, 0.55])


def show_vessels(network, view, colour):
    """The vessels on top of the gel: by their angle to x (the alignment the boundary condition
    induces), their age, or one dark red."""
    d = pv.Show(network, view)
    d.LineWidth = 1.0
    if colour == "solid":
        d.ColorArrayName = ["CELLS", ""]
        d.AmbientColor = d.DiffuseColor = [0.55, 0.0, 0.0]
        return
    array = {"angle": "angle_to_x_deg", "age": "age"}[colour]
    pv.ColorBy(d, ("CELLS", array))
    lut = scalar_bar(view, array, BAR_TITLE[colour], "Turbo" if colour == "angle" else "Viridis (matplotlib)",
                     [0.92, 0.08])
    if colour == "angle":
        lut.RescaleTransferFunction(0.0, 90.0)


def frame_camera(view, gel, kind, aspect):
    """Top: looking down z, parallel projection, the gel filling the width left of the colour
    bars. Oblique: from below-front, perspective."""
    view.ResetCamera()
    camera = view.GetActiveCamera()
    if kind == "oblique":
        camera.Elevation(-55)
        camera.Azimuth(20)
        view.ResetCamera()
        camera.Zoom(1.3)
        return
    x0, x1, y0, y1, _, _ = gel.GetDataInformation().GetBounds()
    view.CameraParallelProjection = 1
    view.CameraViewUp = [0, 1, 0]
    centre = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0]
    # Shift right so the colour bars (right 12 % of the image) do not cover the gel.
    usable = 0.86
    scale = 1.04 * max(0.5 * (y1 - y0), 0.5 * (x1 - x0) / (aspect * usable))
    view.CameraFocalPoint = [centre[0] + scale * aspect * (1 - usable), centre[1], 0.0]
    view.CameraPosition = [centre[0] + scale * aspect * (1 - usable), centre[1], 10.0 * (x1 - x0)]
    view.CameraParallelScale = scale


def parse(argv):
    p = argparse.ArgumentParser(description="the full gel of a run, mirrored and warped (pvbatch)")
    p.add_argument("run", help="run directory with mesh.pvd and vessels.pvd")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--frame", type=int, default=-1, help="frame index (default: the last)")
    p.add_argument("--colour", default="displacement", choices=["displacement", "J", "phi"],
                   help="mesh colouring: |u| (µm), J = det F (points), or φ (cells)")
    p.add_argument("--vessels", default="angle", choices=["angle", "age", "solid"],
                   help="vessel colouring: angle to the x axis (°), segment age (days) or one colour")
    p.add_argument("--size", default="1600x1000", help="image size WxH in pixels")
    p.add_argument("--view", default="top", choices=["top", "oblique"])
    return p.parse_args(argv)


def array_names(source):
    info = source.GetDataInformation()
    return {"point": sorted(source.PointData.keys()), "cell": sorted(source.CellData.keys()),
            "points": info.GetNumberOfPoints(), "cells": info.GetNumberOfCells()}


def main(argv):
    a = parse(argv)
    width, height = (int(v) for v in a.size.lower().split("x"))
    mesh = pv.PVDReader(FileName=os.path.join(a.run, "mesh.pvd"))
    vessels = pv.PVDReader(FileName=os.path.join(a.run, "vessels.pvd"))
    times = list(mesh.TimestepValues) if mesh.TimestepValues else [0.0]
    if not -len(times) <= a.frame < len(times):
        sys.exit(f"full_gel_figure: --frame {a.frame}: the run has frames 0..{len(times) - 1}")
    time = times[a.frame]
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = time

    faces = symmetry_faces(a.run)
    warped = pv.WarpByVector(Input=mesh, Vectors=["POINTS", "displacement"], ScaleFactor=1.0)
    gel = mirrored(warped, faces)
    network = mirrored(vessels, faces)
    outline = mirrored(mesh, faces)  # the undeformed gel, as an outline
    for s in (gel, network, outline):
        s.UpdatePipeline(time)

    view = pv.CreateView("RenderView")
    view.ViewSize = [width, height]
    view.UseColorPaletteForBackground = 0
    view.Background = [1, 1, 1]
    view.OrientationAxesVisibility = 0
    pv.SetActiveView(view)
    show_gel(gel, view, a.colour)
    show_vessels(network, view, a.vessels)
    od = pv.Show(outline, view)
    od.SetRepresentationType("Outline")
    od.ColorArrayName = ["POINTS", ""]
    od.AmbientColor = od.DiffuseColor = [0.2, 0.2, 0.2]

    pv.Render(view)  # the first render resets the camera: frame it after
    frame_camera(view, gel, a.view, width / height)
    pv.Render(view)
    pv.SaveScreenshot(a.out, view, ImageResolution=[width, height])

    info = gel.GetDataInformation()
    print(json.dumps({"time": time, "frames": len(times), "mirror_faces": faces,
                      "mesh": array_names(mesh), "vessels": array_names(vessels),
                      "full_gel": {"bounds": list(info.GetBounds()), "cells": info.GetNumberOfCells(),
                                   "vessel_cells": network.GetDataInformation().GetNumberOfCells()},
                      "out": a.out}))


if __name__ == "__main__":
    main(sys.argv[1:])
