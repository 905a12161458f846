"""Shared paths and small meshes for the halfmesh tests."""

import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
# The bench meshes live beside the checkout, as for the Rust tests.
BENCH = REPO.parent / "shared" / "bench"


@pytest.fixture
def square():
    """A unit square fanned around an off-centre point: 5 points, 4 triangles."""
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.4]])
    faces = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    return points, faces
