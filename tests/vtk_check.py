"""The ParaView side of tests/paraview.rs, through VTK's own XML readers (the ones ParaView
uses), an independent reader of what `swesph replay --vtk` writes.

  read DIR   reads DIR/run.pvd and every file it lists, DIR/bed.vts and DIR/walls.vtp,
             and prints, as JSON, each frame's time, point count, array names and its
             depth array; the bed's extent and elevation; the walls'
             line count and the points of each line.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLStructuredGridReader


def read(reader_type, path):
    reader = reader_type()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK cannot read it (error {reader.GetErrorCode()})")
    return reader.GetOutput()


def arrays(data):
    point = data.GetPointData()
    return {point.GetArrayName(i): vtk_to_numpy(point.GetArray(i)) for i in range(point.GetNumberOfArrays())}


def main(directory):
    series = ET.parse(os.path.join(directory, "run.pvd")).getroot()
    frames = []
    for entry in series.iter("DataSet"):
        data = read(vtkXMLPolyDataReader, os.path.join(directory, entry.get("file")))
        fields = arrays(data)
        points = vtk_to_numpy(data.GetPoints().GetData())
        frames.append({
            "time": float(entry.get("timestep")),
            "points": data.GetNumberOfPoints(),
            "verts": data.GetNumberOfVerts(),
            "arrays": sorted(fields),
            "velocity_components": int(fields["velocity"].shape[1]),
            "depth": fields["depth"].tolist(),
            "z_is_surface": bool((points[:, 2] == fields["surface"]).all()),
        })
    out = {"frames": frames}
    bed_path = os.path.join(directory, "bed.vts")
    if os.path.exists(bed_path):
        bed = read(vtkXMLStructuredGridReader, bed_path)
        elevation = arrays(bed)["elevation"]
        z = vtk_to_numpy(bed.GetPoints().GetData())[:, 2]
        out["bed"] = {
            "extent": list(bed.GetExtent()),
            "elevation": [float(elevation.min()), float(elevation.max())],
            "z_is_elevation": bool((z == elevation).all()),
        }
    walls_path = os.path.join(directory, "walls.vtp")
    if os.path.exists(walls_path):
        walls = read(vtkXMLPolyDataReader, walls_path)
        out["walls"] = {"lines": walls.GetNumberOfLines(), "points": walls.GetNumberOfPoints()}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[2] if sys.argv[1] == "read" else sys.exit(__doc__))
