"""The meshio bridge: a round trip through meshio's own readers and writers."""

import meshio
import numpy as np
import pytest

import halfmesh
from conftest import BENCH




def test_meshio_round_trip(tmp_path):
    d = halfmesh.read(BENCH / "bar" / "mesh.msh")
    m = halfmesh.to_meshio(d)
    assert isinstance(m, meshio.Mesh)
    assert {name: tuple(v) for name, v in m.field_data.items()} == {
        name: (tag, dim) for dim, tag, name in d.groups
    }
    path = tmp_path / "bar.vtu"
    meshio.write(path, m)
    back = halfmesh.from_meshio(meshio.read(path))
    np.testing.assert_array_equal(back.points, d.points)
    np.testing.assert_array_equal(back.triangles, d.triangles)
    np.testing.assert_array_equal(back.triangle_tags, d.triangle_tags)
    np.testing.assert_array_equal(back.lines, d.lines)
    np.testing.assert_array_equal(back.line_tags, d.line_tags)


def test_meshio_reads_the_same_groups():
    ours = halfmesh.read(BENCH / "bar" / "mesh.msh")
    theirs = halfmesh.from_meshio(meshio.read(BENCH / "bar" / "mesh.msh"))
    assert sorted(theirs.groups) == sorted(ours.groups)
    np.testing.assert_array_equal(theirs.triangles, ours.triangles)
    np.testing.assert_array_equal(theirs.line_tags, ours.line_tags)


def test_halfmesh_reads_what_meshio_writes_as_msh22(tmp_path):
    # meshio writes MSH 2.2 binary unless told otherwise.
    ours = halfmesh.read(BENCH / "bar" / "mesh.msh")
    m = meshio.read(BENCH / "bar" / "mesh.msh")
    for binary in (True, False):
        path = tmp_path / f"bar_{binary}.msh"
        meshio.write(path, m, file_format="gmsh22", binary=binary)
        back = halfmesh.read(path)
        assert sorted(back.groups) == sorted(ours.groups)
        np.testing.assert_array_equal(back.points, ours.points)
        np.testing.assert_array_equal(back.triangles, ours.triangles)
        np.testing.assert_array_equal(back.triangle_tags, ours.triangle_tags)
        np.testing.assert_array_equal(back.line_tags, ours.line_tags)


def test_meshio_reads_what_halfmesh_writes(tmp_path):
    d = halfmesh.read(BENCH / "cylinder" / "mesh.msh")
    for ext in ("vtk", "obj"):
        path = tmp_path / f"c.{ext}"
        halfmesh.write(path, d)
        m = halfmesh.from_meshio(meshio.read(path))
        np.testing.assert_array_equal(m.triangles, d.triangles)
        np.testing.assert_allclose(m.points, d.points, rtol=0, atol=0)


def test_to_meshio_from_arrays_and_planar_points():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    m = halfmesh.to_meshio(points, [[0, 1, 2]])
    assert m.cells[0].type == "triangle"
    back = halfmesh.from_meshio(meshio.Mesh(points, [("triangle", np.array([[0, 1, 2]]))]))
    assert back.points.shape == (3, 3) and back.is_planar
    mesh = halfmesh.Mesh(back.points[:, :2], back.triangles)
    mesh.check()
