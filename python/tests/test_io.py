"""read / write in every format, groups included, and the bad-input corpus as typed errors."""

import numpy as np
import pytest

import halfmesh
from conftest import BENCH, DATA

# The error of every file of tests/data/bad (see its README).
BAD = {
    "empty.obj": "empty",
    "empty.msh": "empty",
    "empty.glb": "empty",
    "empty.vtk": "empty",
    "garbage.obj": "parse",
    "garbage.msh": "parse",
    "garbage.glb": "format",
    "garbage.vtk": "parse",
    "truncated.obj": "truncated",
    "truncated.glb": "truncated",
    "index_out_of_range.obj": "index_out_of_range",
    "zero_index.obj": "index_out_of_range",
    "negative_index.obj": "index_out_of_range",
    "nan.obj": "non_finite",
    "inf.obj": "non_finite",
    "inf.msh": "non_finite",
    "points.gltf": "not_triangles",
    "lines.gltf": "not_triangles",
    "missing_buffer.gltf": "missing",
    "no_nodes.msh": "missing",
    "unknown_element.msh": "unsupported_element",
    "huge_count.msh": "count_too_large",
    "huge_count_binary.msh": "count_too_large",
    "hello.obj": "parse",
    "lfs_pointer.obj": "parse",
    "no_triangles.obj": "empty",
    "no_triangles.msh": "empty",
    "no_triangles.vtk": "empty",
    "no_triangles.gltf": "empty",
    "empty.ply": "empty",
    "no_triangles.ply": "empty",
    "huge_count.ply": "count_too_large",
    "index_out_of_range.ply": "index_out_of_range",
    "nan.ply": "non_finite",
    "truncated_binary.ply": "truncated",
    "empty.stl": "empty",
    "no_triangles.stl": "empty",
    "nan.stl": "non_finite",
    "truncated.stl": "truncated",
    "count_mismatch.stl": "size_mismatch",
}
# Files that read, but are no half-edge mesh.
NOT_MANIFOLD = {"nonmanifold_edge.obj": "non_manifold_edge", "bowtie.obj": "non_manifold_vertex"}


def test_the_corpus_is_covered():
    names = {p.name for p in (DATA / "bad").iterdir() if p.name != "README.md"}
    assert names == set(BAD) | set(NOT_MANIFOLD)


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_file_raises_io_error(name):
    with pytest.raises(halfmesh.IoError) as err:
        halfmesh.read(DATA / "bad" / name)
    assert err.value.reason == BAD[name]
    assert err.value.path.endswith(name)
    assert name in str(err.value)
    assert isinstance(err.value, OSError)


def test_io_error_names_the_line():
    with pytest.raises(halfmesh.IoError) as err:
        halfmesh.read(DATA / "bad" / "nan.obj")
    assert err.value.line == 3


@pytest.mark.parametrize("name", sorted(NOT_MANIFOLD))
def test_non_manifold_file_raises_build_error(name):
    d = halfmesh.read(DATA / "bad" / name)
    with pytest.raises(halfmesh.BuildError) as err:
        halfmesh.Mesh(d.points, d.triangles)
    assert err.value.reason == NOT_MANIFOLD[name]
    assert err.value.element is not None


def test_msh_groups():
    d = halfmesh.read(BENCH / "bar" / "mesh.msh")
    assert d.points.shape == (3650, 3) and d.triangles.shape == (6936, 3)
    assert d.is_planar
    names = {(dim, name) for dim, _, name in d.groups}
    assert {(1, "outer"), (1, "bar"), (2, "domain")} <= names
    bar = next(tag for dim, tag, name in d.groups if dim == 1 and name == "bar")
    bar_vertices = np.unique(d.lines[d.line_tags == bar])
    assert len(bar_vertices) == 246


@pytest.mark.parametrize("ext", ["obj", "msh", "vtk", "glb", "gltf", "ply", "stl"])
def test_write_read_round_trip(tmp_path, ext):
    d = halfmesh.read(BENCH / "cylinder" / "mesh.msh")
    out = tmp_path / f"copy.{ext}"
    halfmesh.write(out, d)
    back = halfmesh.read(out)
    if ext == "stl":
        # Binary STL stores float32 corners per triangle; reading welds them
        # again, numbering vertices by first appearance.
        assert back.triangles.shape == d.triangles.shape
        np.testing.assert_allclose(back.points[back.triangles], d.points[d.triangles],
                                   rtol=0, atol=1e-5)
        return
    np.testing.assert_array_equal(back.triangles, d.triangles)
    np.testing.assert_allclose(back.points, d.points, rtol=0, atol=1e-6 if ext in ("glb", "gltf") else 0)
    if ext == "msh":
        assert back.groups == d.groups
        np.testing.assert_array_equal(back.lines, d.lines)
        np.testing.assert_array_equal(back.line_tags, d.line_tags)


def test_write_arrays_and_pictures(tmp_path):
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    halfmesh.write(tmp_path / "t.obj", points, [[0, 1, 2]])
    assert halfmesh.read(tmp_path / "t.obj").points.shape == (3, 3)
    halfmesh.write(tmp_path / "t.png", points, [[0, 1, 2]])
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"
    halfmesh.write(tmp_path / "t.svg", points, [[0, 1, 2]])
    assert b"<svg" in (tmp_path / "t.svg").read_bytes()
    with pytest.raises(halfmesh.IoError) as err:
        halfmesh.read(tmp_path / "t.png")
    assert err.value.reason == "unsupported"
    with pytest.raises(halfmesh.IoError) as err:
        halfmesh.write(tmp_path / "t.xyz", points, [[0, 1, 2]])
    assert err.value.reason == "unknown_format"
    with pytest.raises(ValueError, match="unknown format"):
        halfmesh.write(tmp_path / "t.obj", points, [[0, 1, 2]], format="xyz")
    with pytest.raises(halfmesh.IoError) as err:
        halfmesh.write(tmp_path / "bad.obj", points, [[0, 1, 5]])
    assert err.value.reason == "index_out_of_range"
    assert not (tmp_path / "bad.obj").exists()
