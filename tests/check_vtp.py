#!/usr/bin/python3
"""Load .vtp files with VTK 9 and check their size and arrays.
usage: check_vtp.py --points N --lines M [--array NAME ...] FILE...
Exit 0 if every file loads without a VTK error and matches; 1 otherwise (message on stderr)."""
import argparse
import sys

import vtk


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, required=True)
    ap.add_argument("--lines", type=int, required=True)
    ap.add_argument("--array", action="append", default=[], help="point-data array that must exist")
    ap.add_argument("--cell-array", action="append", default=[], help="cell-data array that must exist")
    ap.add_argument("files", nargs="+")
    a = ap.parse_args()
    errors = []

    def on_error(obj, event):
        errors.append(event)

    for path in a.files:
        r = vtk.vtkXMLPolyDataReader()
        r.AddObserver("ErrorEvent", on_error)
        r.SetFileName(path)
        r.Update()
        if errors or r.GetErrorCode() != 0:
            sys.exit(f"{path}: VTK reader reported an error")
        pd = r.GetOutput()
        if pd.GetNumberOfPoints() != a.points:
            sys.exit(f"{path}: {pd.GetNumberOfPoints()} points, expected {a.points}")
        if pd.GetNumberOfLines() != a.lines:
            sys.exit(f"{path}: {pd.GetNumberOfLines()} lines, expected {a.lines}")
        if a.lines > 0:
            per = a.points // a.lines
            cells = pd.GetLines()
            ids = vtk.vtkIdList()
            cells.InitTraversal()
            while cells.GetNextCell(ids):
                if ids.GetNumberOfIds() != per:
                    sys.exit(f"{path}: a polyline has {ids.GetNumberOfIds()} points, expected {per}")
        for name in a.array:
            arr = pd.GetPointData().GetArray(name)
            if arr is None or arr.GetNumberOfTuples() != a.points:
                sys.exit(f"{path}: point array {name} missing or wrong length")
            for i in range(arr.GetNumberOfTuples()):
                for c in range(arr.GetNumberOfComponents()):
                    v = arr.GetComponent(i, c)
                    if v != v:
                        sys.exit(f"{path}: point array {name} has NaN")
        for name in a.cell_array:
            arr = pd.GetCellData().GetArray(name)
            if arr is None or arr.GetNumberOfTuples() != a.lines:
                sys.exit(f"{path}: cell array {name} missing or wrong length")
    print(f"ok: {len(a.files)} files, {a.points} points, {a.lines} lines each")


if __name__ == "__main__":
    main()
