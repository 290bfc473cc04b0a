#!/usr/bin/python3
"""Load a `skein run` output directory into Python (numpy; VTK optional).

    import skein_load
    run = skein_load.load_run("build/demo")
    t = run["series"]["t"]                      # simulated time (s), numpy array
    omega_z = run["series"]["omega_z"]          # rad/s; every column of series.csv by name
    for time, path in run["frames"]:            # (t, frames/fibers_NNNNNN.vtp), t == series t
        pass
    print(run["config"]["fibers"]["count"])     # run.ini as {section: {key: value}}
    fib = skein_load.read_frame(run["frames"][-1][1])   # needs `import vtk`
    print(fib["points"].shape, fib["point_data"]["tension"][:3])

load_run(dir, series=None) returns {"series": {column: numpy array}, "frames": [(t, path),
...] of frames/<series>_NNNNNN.vtp in order (fibers, or carpet for a carpet run), "config": {section: {key: str}}, "dir": dir}.
Frame times are those of series.csv (one row per frame); run.pvd holds the same. Units
and the meaning of every column and array: docs/outputs.md. As a script:
    skein_load.py RUN_DIR [-o SUMMARY.txt]  prints the columns and frames of a run.
"""
import argparse
import glob
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from skein_ini import read_config  # noqa: E402 (run.ini reader shared with the stdlib tools)


def read_series(path):
    """series.csv as {column: float array} ('nan' allowed)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        if not header or header[0] != "step":
            raise ValueError("%s: not a skein series (first column is not 'step')" % path)
        rows = [line.strip().split(",") for line in f if line.strip()]
    data = np.array([[float(v) for v in r] for r in rows], dtype=float).reshape(len(rows), len(header))
    return {name: data[:, i] for i, name in enumerate(header)}


def load_run(run_dir, series=None):
    """The run in run_dir: series, frames with their times, resolved config. series: the frame
    series to list (fibers, flow, wall, carpet, defects); default fibers, or carpet for a
    carpet run."""
    spath = os.path.join(run_dir, "series.csv")
    if not os.path.isfile(spath):
        raise FileNotFoundError("%s: no series.csv (is this a `skein run` output directory?)" % run_dir)
    ser = read_series(spath)
    if series is None:
        series = "fibers" if glob.glob(os.path.join(run_dir, "frames", "fibers_*.vtp")) else "carpet"
    files = sorted(glob.glob(os.path.join(run_dir, "frames", "%s_[0-9]*.vtp" % series)))
    frames = []
    for path in files:
        k = int(re.search(r"_(\d+)\.vtp$", path).group(1))
        if k < len(ser["t"]):
            frames.append((float(ser["t"][k]), path))
    cpath = os.path.join(run_dir, "run.ini")
    config = read_config(cpath) if os.path.isfile(cpath) else {}
    return {"series": ser, "frames": frames, "config": config, "dir": run_dir}


def read_frame(path):
    """One .vtp frame through VTK (any format VTK reads, compressed or appended included):
    {"points": (n, 3), "point_data": {name: array}, "cell_data": {...}, "time": t or None,
    "lines": [index arrays]}."""
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError as e:
        raise ImportError("read_frame needs VTK's Python module (Debian: python3-vtk9 or python3-paraview)") from e
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise ValueError("%s: VTK could not read the file" % path)
    pd = r.GetOutput()

    def arrays(d):
        return {d.GetArrayName(i): vtk_to_numpy(d.GetArray(i)) for i in range(d.GetNumberOfArrays())}

    pts = vtk_to_numpy(pd.GetPoints().GetData()) if pd.GetPoints() else np.zeros((0, 3))
    lines, ids = [], vtk.vtkIdList()
    ca = pd.GetLines()
    ca.InitTraversal()
    while ca.GetNextCell(ids):
        lines.append(np.array([ids.GetId(j) for j in range(ids.GetNumberOfIds())]))
    fd = pd.GetFieldData().GetArray("TimeValue")
    return {"points": pts, "point_data": arrays(pd.GetPointData()), "cell_data": arrays(pd.GetCellData()),
            "time": fd.GetValue(0) if fd is not None else None, "lines": lines}


def main():
    ap = argparse.ArgumentParser(description="Summary of a skein run directory (columns, frames, config).")
    ap.add_argument("run_dir")
    ap.add_argument("-o", "--output", help="write the summary here instead of stdout")
    a = ap.parse_args()
    try:
        run = load_run(a.run_dir)
    except (OSError, ValueError) as e:
        sys.exit("skein_load.py: %s" % e)
    s = run["series"]
    lines = ["run %s: %d rows, t = %g .. %g s" % (a.run_dir, len(s["t"]), s["t"][0], s["t"][-1]),
             "columns: " + ", ".join(s), "%d frames (%s)" % (len(run["frames"]),
             os.path.basename(run["frames"][0][1]).split("_")[0] if run["frames"] else "none")]
    for sec in sorted(run["config"]):
        lines.append("[%s] %d keys" % (sec, len(run["config"][sec]) if isinstance(run["config"][sec], dict) else 0))
    text = "\n".join(lines) + "\n"
    if a.output:
        with open(a.output, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
