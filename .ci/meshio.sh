#!/usr/bin/env bash
# Independent read-back: files written by `halfmesh convert` are read with Python's
# meshio and compared with the input (also read by meshio). Exits non-zero on failure.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
input="$root/../shared/bench/cylinder/mesh.msh"
if [ ! -f "$input" ]; then
  echo "meshio.sh: missing $input (shared/ must sit beside the repository)" >&2
  exit 1
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check meshio

# The dev build `cargo test` made (a release build would double CI time, and
# a build of the binary alone would resolve other features and compile again).
bin="$root/target/debug/halfmesh"
if [ ! -x "$bin" ]; then
  cargo build --quiet --manifest-path "$root/Cargo.toml" --bin halfmesh
fi
"$bin" convert "$input" "$work/out.msh"
"$bin" convert "$input" "$work/out.vtk"

"$work/venv/bin/python" - "$input" "$work/out.msh" "$work/out.vtk" <<'PY'
import sys
import meshio
import numpy as np

src, msh, vtk = sys.argv[1:4]
ref = meshio.read(src)
ref_tri = ref.cells_dict["triangle"]
assert len(ref.points) == 1061 and len(ref_tri) == 1991, (len(ref.points), len(ref_tri))

def compare(path):
    m = meshio.read(path)
    tri = m.cells_dict.get("triangle")
    assert tri is not None, f"{path}: no triangles"
    assert len(m.points) == 1061, f"{path}: {len(m.points)} points"
    assert len(tri) == 1991, f"{path}: {len(tri)} triangles"
    err = float(np.abs(np.asarray(m.points)[:, :3] - ref.points[:, :3]).max())
    assert err <= 1e-12, f"{path}: coordinates differ by {err}"
    assert np.array_equal(tri, ref_tri), f"{path}: triangles differ"
    print(f"{path}: 1061 points, 1991 triangles, max coordinate difference {err:g}")
    return m

m = compare(msh)
names = {k: [int(x) for x in v] for k, v in m.field_data.items()}
want = {"outer": [1, 1], "cylinder": [2, 1], "domain": [3, 2]}
assert names == want, f"{msh}: physical groups {names}, expected {want}"
lines = m.cells_dict.get("line")
assert lines is not None and len(lines) == len(ref.cells_dict["line"]), f"{msh}: line elements"
print(f"{msh}: physical groups {sorted(names)}")

v = compare(vtk)
print(f"{vtk}: cell data {sorted(v.cell_data)}")
PY
echo "meshio.sh: OK"
