"""Python against Rust in the same run.

1. Deformation of ../shared/bench/particles: ``halfmesh.deform`` from Python
   against the ``halfmesh-deform`` command line (release build) on the same
   case, alternating, medians of RUNS runs. Rust's time is the sum of the
   steps' seconds in its report.json (the deformation itself, without reading
   and writing files); Python's is the wall time of the whole call (array
   checks and copies, mesh validation, the path check, the steps, results
   to numpy). The CLI validates the mesh too, outside its steps' seconds;
   that validation (``Mesh(points, triangles).check()``, the same Rust code)
   is timed alone, so the second ratio compares like with like.
2. Arrays in and out at 1M triangles (a structured grid made with numpy):
   ``Mesh(points, faces)`` (checks, one copy into Rust, the half-edge build),
   ``Mesh.to_arrays()``, and the bare crossing of ``MeshData(points, faces)``
   (checks and copy in, arrays out again, no mesh), each the median of RUNS.

    python python/bench.py [RUNS]      (HALFMESH_DEFORM=path/to/halfmesh-deform)

The CLI is taken from $HALFMESH_DEFORM, else target/release/halfmesh-deform
(``cargo build --release -p halfmesh-deform``).
"""

import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import halfmesh

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASE = ROOT.parent / "shared" / "bench" / "particles"


def rust_deform(cli, out):
    r = subprocess.run(
        [str(cli), str(CASE / "mesh.msh"), str(CASE / "motion.json"), "-o", str(out),
         "--no-pictures", "--json"],
        capture_output=True, text=True, check=True,
    )
    report = json.loads(r.stdout)
    return sum(s["seconds"] for s in report["steps"]), report


def python_deform(data, motion):
    t = time.perf_counter()
    result = halfmesh.deform(data, moves=motion)
    return time.perf_counter() - t, result.report


def grid(n):
    """(n+1)^2 points, 2 n^2 counter-clockwise triangles."""
    x, y = np.meshgrid(np.arange(n + 1, dtype=float), np.arange(n + 1, dtype=float))
    points = np.column_stack([x.ravel(), y.ravel()])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    a = (j * (n + 1) + i).ravel()
    b, c, d = a + 1, a + n + 2, a + n + 1
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return points, faces


def median_time(f, runs):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    cli = pathlib.Path(os.environ.get("HALFMESH_DEFORM", ROOT / "target" / "release" / "halfmesh-deform"))
    data = halfmesh.read(CASE / "mesh.msh")
    motion = json.loads((CASE / "motion.json").read_text())
    rust, python, python_steps = [], [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(runs):
            r, r_report = rust_deform(cli, out)
            p, p_report = python_deform(data, motion)
            rust.append(r)
            python.append(p)
            python_steps.append(sum(s["seconds"] for s in p_report["steps"]))
    same = [s["quality"] for s in r_report["steps"]] == [s["quality"] for s in p_report["steps"]]
    r, p = statistics.median(rust), statistics.median(python)
    planar = data.points[:, :2].copy()
    v = median_time(lambda: halfmesh.Mesh(planar, data.triangles).check(), runs)
    print(f"deform particles ({len(data.triangles)} triangles), median of {runs}:")
    print(f"  rust (CLI, sum of steps)  {r:8.3f} s")
    print(f"  mesh validation           {v:8.3f} s")
    print(f"  python (whole call)       {p:8.3f} s   ratio to steps {p / r:.3f}, "
          f"to steps + validation {p / (r + v):.3f}   same quality: {same}")
    # The same steps timed inside both runs: the call's own cost is the
    # difference, which the machine's noise on the steps does not hide.
    ps = statistics.median(python_steps)
    extra = statistics.median(a - b for a, b in zip(python, python_steps))
    print(f"  python (sum of steps)     {ps:8.3f} s   ratio to the CLI's {ps / r:.3f}")
    print(f"  python call outside steps {extra:8.3f} s   ({100 * extra / ps:.1f} % of its steps; "
          f"validation and path checks the CLI also makes outside its steps)")

    points, faces = grid(708)
    print(f"arrays at {len(faces)} triangles, {len(points)} points, median of {runs}:")
    mesh = halfmesh.Mesh(points, faces)
    t_build = median_time(lambda: halfmesh.Mesh(points, faces), runs)
    t_out = median_time(mesh.to_arrays, runs)
    t_cross = median_time(lambda: halfmesh.MeshData(points, faces), runs)
    p, f = mesh.to_arrays()
    assert np.array_equal(p, points) and np.array_equal(f, faces)
    print(f"  Mesh(points, faces)       {1e3 * t_build:8.1f} ms  (checks, copy, half-edge build)")
    print(f"  Mesh.to_arrays()          {1e3 * t_out:8.1f} ms")
    print(f"  MeshData(points, faces)   {1e3 * t_cross:8.1f} ms  (in and out again, no mesh)")


if __name__ == "__main__":
    main()
