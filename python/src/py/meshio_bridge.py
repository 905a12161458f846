"""meshio <-> halfmesh.MeshData (compiled into the extension module).

meshio is optional: it is imported when one of these functions is called,
and a missing meshio raises ImportError saying how to get it.
"""

import numpy as np


def _meshio():
    try:
        import meshio
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "halfmesh.from_meshio / to_meshio need meshio: pip install meshio"
        ) from e
    return meshio


_TAG_KEYS = ("gmsh:physical", "cell_tags", "CellEntityIds", "medit:ref")


def _cell_tags(mesh, index, n):
    for key in _TAG_KEYS:
        blocks = mesh.cell_data.get(key)
        if blocks is not None and index < len(blocks):
            return np.asarray(blocks[index]).reshape(-1).astype(np.uint32)
    return np.zeros(n, dtype=np.uint32)


def from_meshio(mesh):
    """A ``MeshData`` from a ``meshio.Mesh``.

    Takes the ``triangle`` and ``line`` cell blocks, their tags from
    ``cell_data["gmsh:physical"]`` (or ``cell_tags``, ``CellEntityIds``,
    ``medit:ref``) and the named groups from ``field_data``
    (``name -> [tag, dim]``, as meshio's Gmsh reader gives them). Other
    cell types are ignored; points of width 2 get ``z = 0``.
    """
    _meshio()
    points = np.asarray(mesh.points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ValueError(f"meshio points must have shape (n, 2) or (n, 3), got {points.shape}")
    if points.shape[1] == 2:
        points = np.hstack([points, np.zeros((len(points), 1))])
    parts = {"triangle": ([], []), "line": ([], [])}
    for i, block in enumerate(mesh.cells):
        if block.type in parts:
            data = np.asarray(block.data, dtype=np.int64)
            parts[block.type][0].append(data)
            parts[block.type][1].append(_cell_tags(mesh, i, len(data)))

    def joined(kind, width):
        cells, tags = parts[kind]
        if not cells:
            return np.zeros((0, width), np.int64), np.zeros(0, np.uint32)
        return np.concatenate(cells), np.concatenate(tags)

    triangles, triangle_tags = joined("triangle", 3)
    lines, line_tags = joined("line", 2)
    groups = []
    for name, value in (mesh.field_data or {}).items():
        v = np.asarray(value).reshape(-1)
        if len(v) >= 2 and int(v[1]) in (1, 2) and int(v[0]) > 0:
            groups.append((int(v[1]), int(v[0]), str(name)))
    groups.sort()
    return MeshData(  # noqa: F821 - set by the extension module
        points,
        triangles,
        triangle_tags=triangle_tags,
        lines=lines,
        line_tags=line_tags,
        groups=groups,
    )


def to_meshio(mesh, triangles=None, *, triangle_tags=None, lines=None, line_tags=None, groups=None):
    """A ``meshio.Mesh`` from a ``MeshData``, or from points and triangles.

    Triangles and lines become cell blocks; non-zero tags become
    ``cell_data["gmsh:physical"]`` (and ``"gmsh:geometrical"``, which
    meshio's Gmsh writer needs), and groups ``field_data`` entries
    ``name -> [tag, dim]``.
    """
    meshio = _meshio()
    if isinstance(mesh, MeshData):  # noqa: F821
        if triangles is not None:
            raise ValueError("give either a MeshData or points and triangles, not both")
        data = mesh
    else:
        if triangles is None:
            raise ValueError("to_meshio needs triangles with points (or a MeshData)")
        data = MeshData(  # noqa: F821
            mesh,
            triangles,
            triangle_tags=triangle_tags,
            lines=lines,
            line_tags=line_tags,
            groups=groups,
        )
    cells = [("triangle", data.triangles)]
    tags = [data.triangle_tags]
    if len(data.lines):
        cells.append(("line", data.lines))
        tags.append(data.line_tags)
    cell_data = {}
    if any(t.any() for t in tags):
        cell_data["gmsh:physical"] = [t.astype(np.int64) for t in tags]
        cell_data["gmsh:geometrical"] = [t.astype(np.int64) for t in tags]
    field_data = {name: np.array([tag, dim]) for dim, tag, name in data.groups}
    return meshio.Mesh(data.points, cells, cell_data=cell_data, field_data=field_data)
