"""repair, quality and delaunay on arrays."""

import numpy as np
import pytest

import halfmesh
from conftest import DATA


def test_repair_welds_a_soup_into_a_mesh():
    # Two triangles of a square, each with its own copies of the shared corners.
    points = np.array([[0, 0], [1, 0], [1, 1], [0, 0], [1, 1], [0, 1]], dtype=float)
    faces = np.array([[0, 1, 2], [3, 4, 5]])
    assert len(halfmesh.Mesh(points, faces).boundary_loops()) == 2
    p, f, report = halfmesh.repair(points, faces)
    assert p.shape == (4, 2)
    assert report["welded"]["count"] == 2
    m = halfmesh.Mesh(p, f)
    m.check()
    assert len(m.boundary_loops()) == 1


def test_repair_splits_a_bowtie():
    d = halfmesh.read(DATA / "bad" / "bowtie.obj")
    p, f, report = halfmesh.repair(d.points, d.triangles)
    assert report["bowtie_vertices"]["count"] == 1
    halfmesh.Mesh(p, f).check()


def test_repair_errors():
    with pytest.raises(halfmesh.RepairError) as err:
        halfmesh.repair(np.array([[0, 0], [1, 0], [0, np.inf]]), [[0, 1, 2]])
    assert err.value.reason == "non_finite"
    with pytest.raises(halfmesh.RepairError) as err:
        halfmesh.repair(np.array([[0.0, 0], [1, 0], [0, 1]]), [[0, 1, 2]], weld=-1.0)
    assert err.value.reason == "invalid_tolerance"
    with pytest.raises(ValueError, match="non_orientable"):
        halfmesh.repair(np.array([[0.0, 0], [1, 0], [0, 1]]), [[0, 1, 2]], non_orientable="x")


def test_quality():
    h = np.sqrt(3) / 2
    points = np.array([[0, 0], [1, 0], [0.5, h], [1.5, h]])
    q = halfmesh.quality(points, [[0, 1, 2], [1, 3, 2]], per_triangle=True)
    assert q["inverted"] == 0
    assert q["min"] == pytest.approx(1.0)
    np.testing.assert_allclose(q["imr"], [1.0, 1.0])
    q = halfmesh.quality(points, [[0, 2, 1]], per_triangle=True)
    assert q["inverted"] == 1 and q["imr"][0] < 0
    with pytest.raises(ValueError, match="planar"):
        halfmesh.quality(np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]])
    with pytest.raises(ValueError, match="past the"):
        halfmesh.quality(points, [[0, 1, 9]])


def test_delaunay_flips_the_long_diagonal():
    # A flat kite split along its long diagonal: the short one is Delaunay.
    points = np.array([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    tris, report = halfmesh.delaunay(points, faces)
    assert report == {"flips": 1, "remaining": 0}
    assert sorted(map(sorted, tris.tolist())) == [[0, 1, 3], [1, 2, 3]]
    # The same edge as a constraint stays.
    tris, report = halfmesh.delaunay(points, faces, keep=[[0, 2]])
    assert report["flips"] == 0
    assert sorted(map(sorted, tris.tolist())) == [[0, 1, 2], [0, 2, 3]]
    with pytest.raises(ValueError, match="keep"):
        halfmesh.delaunay(points, faces, keep=[[1, 3]])
