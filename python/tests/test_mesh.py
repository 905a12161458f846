"""The Mesh class: building, queries in rows and handles, validated edits, typed errors."""

import numpy as np
import pytest

import halfmesh


def test_round_trip_and_counts(square):
    points, faces = square
    m = halfmesh.Mesh(points, faces)
    assert m.dim == 2
    assert (m.n_vertices, m.n_edges, m.n_faces) == (5, 8, 4)
    m.check()
    p, f = m.to_arrays()
    assert p.dtype == np.float64 and f.dtype == np.int64
    np.testing.assert_array_equal(p, points)
    np.testing.assert_array_equal(f, faces)
    assert len(m.vertices()) == 5 and len(m.faces()) == 4 and len(m.edges()) == 8


def test_bulk_queries_answer_in_rows(square):
    points, faces = square
    m = halfmesh.Mesh(points, faces)
    ev = m.edge_vertices()
    assert ev.shape == (8, 2)
    face_edges = {frozenset((int(t[k]), int(t[(k + 1) % 3]))) for t in faces for k in range(3)}
    assert {frozenset(map(int, e)) for e in ev} == face_edges
    loops = m.boundary_loops()
    assert len(loops) == 1
    assert sorted(loops[0].tolist()) == [0, 1, 2, 3]
    offsets, nbrs = m.adjacency()
    assert offsets.shape == (6,)
    assert sorted(nbrs[offsets[4]:offsets[5]].tolist()) == [0, 1, 2, 3]
    # Handles and rows agree: the neighbours of the centre's handle are the corners' handles.
    vs = m.vertices()
    assert sorted(m.neighbors(int(vs[4])).tolist()) == sorted(vs[:4].tolist())
    np.testing.assert_array_equal(m.position(int(vs[4])), points[4])


def test_flip_refused_on_boundary_leaves_mesh_unchanged(square):
    m = halfmesh.Mesh(*square)
    before = m.to_arrays()
    boundary = next(int(e) for e in m.edges() if m.is_boundary_edge(int(e)))
    assert not m.can_flip(boundary)
    with pytest.raises(halfmesh.FlipError) as err:
        m.flip(boundary)
    assert err.value.reason == "boundary"
    assert err.value.element == ("edge", boundary)
    assert "boundary" in str(err.value)
    for a, b in zip(before, m.to_arrays()):
        np.testing.assert_array_equal(a, b)


def test_flip_not_convex_and_ok():
    # A kite whose diagonal flip would be non-convex one way.
    points = np.array([[0.0, 0.0], [2.0, 0.0], [0.3, 0.3], [0.0, 2.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    m = halfmesh.Mesh(points, faces)
    e = next(int(e) for e in m.edges() if not m.is_boundary_edge(int(e)))
    with pytest.raises(halfmesh.FlipError) as err:
        m.flip(e)
    assert err.value.reason == "not_convex"
    m2 = halfmesh.Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), faces)
    e2 = next(int(e) for e in m2.edges() if not m2.is_boundary_edge(int(e)))
    assert m2.can_flip(e2)
    m2.flip(e2)
    m2.check()
    assert sorted(map(sorted, m2.to_arrays()[1].tolist())) == [[0, 1, 3], [1, 2, 3]]


def test_split_then_collapse_back(square):
    m = halfmesh.Mesh(*square)
    inner = next(int(e) for e in m.edges() if not m.is_boundary_edge(int(e)))
    a, b = m.edge_endpoints(inner)
    v = m.split(inner)
    assert m.n_vertices == 6 and m.n_faces == 6
    np.testing.assert_allclose(m.position(v), (m.position(a) + m.position(b)) / 2)
    m.check()
    h = m.find_halfedge(v, b)
    assert m.halfedge_vertices(h) == (v, b)
    assert m.can_collapse(h)
    kept = m.collapse(h)
    assert kept == b
    assert m.n_vertices == 5 and m.n_faces == 4
    m.check()
    # The removed vertex's handle is now stale, and says so.
    with pytest.raises(ValueError):
        m.position(v)


def test_split_refused_outside_and_stale_edges(square):
    m = halfmesh.Mesh(*square)
    inner = next(int(e) for e in m.edges() if not m.is_boundary_edge(int(e)))
    assert not m.can_split(inner, at=[5.0, 5.0])
    with pytest.raises(halfmesh.SplitError) as err:
        m.split(inner, at=[5.0, 5.0])
    assert err.value.reason == "would_invert"
    with pytest.raises(ValueError, match="2 coordinates"):
        m.split(inner, at=[0.5])
    with pytest.raises(halfmesh.FlipError) as err:
        m.flip(12345)
    assert err.value.reason == "stale"


def test_collapse_refused_reason():
    # A single triangle can lose neither its face nor a boundary edge.
    one = halfmesh.Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([[0, 1, 2]]))
    e = int(one.edges()[0])
    h0, _ = one.edge_halfedges(e)
    assert not one.can_collapse(h0)
    with pytest.raises(halfmesh.CollapseError) as err:
        one.collapse(h0)
    assert err.value.reason in {"boundary_loop_too_short", "too_small"}
    assert err.value.element == ("halfedge", h0)


def test_surface_mesh():
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int32)
    m = halfmesh.Mesh(points, faces)
    assert m.dim == 3
    m.check()
    assert m.boundary_loops() == []
    assert m.to_arrays()[0].shape == (4, 3)
    with pytest.raises(ValueError, match="planar"):
        m.inverted_count()


def test_wrong_dtype_and_shape(square):
    points, faces = square
    with pytest.raises(TypeError, match="float64"):
        halfmesh.Mesh(points.astype(np.float32), faces)
    with pytest.raises(TypeError, match="float64"):
        halfmesh.Mesh(points.astype(np.int64), faces)
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        halfmesh.Mesh(np.zeros((5, 4)), faces)
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        halfmesh.Mesh(np.zeros(10), faces)
    with pytest.raises(TypeError, match="integer"):
        halfmesh.Mesh(points, faces.astype(float))
    with pytest.raises(ValueError, match=r"\(m, 3\)"):
        halfmesh.Mesh(points, faces[:, :2])
    bad = faces.copy()
    bad[2, 1] = -1
    with pytest.raises(ValueError, match=r"faces\[2, 1\] = -1"):
        halfmesh.Mesh(points, bad)
    # Lists are converted; uint32 and Fortran-ordered arrays are read as they are.
    m = halfmesh.Mesh(points.tolist(), faces.tolist())
    assert m.n_faces == 4
    m = halfmesh.Mesh(np.asfortranarray(points), faces.astype(np.uint32))
    np.testing.assert_array_equal(m.to_arrays()[0], points)


def test_build_error_names_the_element():
    points = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, -1]], dtype=float)
    # Three faces on edge (0, 1).
    faces = np.array([[0, 1, 2], [1, 0, 4], [0, 1, 3]])
    with pytest.raises(halfmesh.BuildError) as err:
        halfmesh.Mesh(points, faces)
    assert err.value.reason in {"non_manifold_edge", "inconsistent_orientation"}
    assert isinstance(err.value, ValueError) and isinstance(err.value, halfmesh.HalfmeshError)
    with pytest.raises(halfmesh.BuildError) as err:
        halfmesh.Mesh(points, np.array([[0, 1, 7]]))
    assert err.value.reason == "index_out_of_range"
    assert err.value.element == ("face", 0)
    nan = points.copy()
    nan[3, 0] = np.nan
    with pytest.raises(halfmesh.BuildError) as err:
        halfmesh.Mesh(nan, np.array([[0, 1, 2]]))
    assert err.value.reason == "non_finite_coordinate"
    assert err.value.element == ("vertex", 3)


def test_check_reports_inverted_face():
    m = halfmesh.Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([[0, 2, 1]]))
    assert m.inverted_count() == 1
    with pytest.raises(halfmesh.InvariantError) as err:
        m.check()
    assert err.value.reason == "inverted_face"
    assert err.value.element == ("face", int(m.faces()[0]))


def test_panic_becomes_internal_error():
    with pytest.raises(halfmesh.InternalError, match="barrier test"):
        halfmesh._panic("barrier test")
    # The interpreter and the module still work.
    assert halfmesh.Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), [[0, 1, 2]]).n_faces == 1
