"""Half-edge triangle meshes with validated edits, exact predicates, repair,
I/O and topology-adaptive deformation, on numpy arrays.

Points are float64 ``(n, 2)`` (planar) or ``(n, 3)``; triangles are integer
``(m, 3)``, counter-clockwise. Results are new numpy arrays (int64 indices).
"""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_Floats = npt.ArrayLike
_Ints = npt.ArrayLike
_Group = Tuple[int, int, str]

class HalfmeshError(Exception):
    """Base class of every halfmesh error."""

    reason: str
    """The Rust error variant in snake_case, e.g. ``"not_convex"``."""
    element: Optional[Tuple[str, int]]
    """What the error is about: ``(kind, index or handle)``, or ``None``."""

class BuildError(HalfmeshError, ValueError):
    """The arrays do not form a valid half-edge mesh; ``element`` names the face or vertex."""

class InvariantError(HalfmeshError):
    """``Mesh.check`` found a broken invariant (e.g. an inverted face)."""

class FlipError(HalfmeshError):
    """An edge flip was refused; the mesh is unchanged."""

class SplitError(HalfmeshError):
    """An edge split was refused; the mesh is unchanged."""

class CollapseError(HalfmeshError):
    """A half-edge collapse was refused; the mesh is unchanged."""

class IoError(HalfmeshError, OSError):
    """A file could not be read or written."""

    path: str
    """The file."""
    line: Optional[int]
    """The 1-based line of the problem, when the format has lines."""

class RepairError(HalfmeshError, ValueError):
    """Input that repair cannot turn into a mesh."""

class DeformError(HalfmeshError):
    """The deformation could not run (bad motion, unknown group, failed solve)."""

class InternalError(HalfmeshError, RuntimeError):
    """A defect inside halfmesh (a Rust panic), caught before it could abort Python."""

class Mesh:
    """A half-edge triangle mesh, planar (points of width 2) or a surface in 3D.

    Bulk queries answer in rows of ``to_arrays()``; edits and per-element
    queries use integer handles, valid while their element lives. Every
    edit is checked first and leaves the mesh unchanged when refused.
    """

    def __init__(self, points: _Floats, faces: _Ints) -> None:
        """Builds the mesh; raises ``BuildError`` naming the bad face or vertex."""
    @property
    def dim(self) -> int:
        """2 for a planar mesh, 3 for a surface."""
    @property
    def n_vertices(self) -> int:
        """Number of live vertices."""
    @property
    def n_edges(self) -> int:
        """Number of live edges."""
    @property
    def n_faces(self) -> int:
        """Number of live faces."""
    def check(self) -> None:
        """Checks every invariant (planar: every face strictly counter-clockwise); raises ``InvariantError``."""
    def to_arrays(self) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """``(points, faces)``: float64 ``(n, dim)`` and int64 ``(m, 3)``."""
    def vertices(self) -> npt.NDArray[np.uint64]:
        """Vertex handles, by row."""
    def edges(self) -> npt.NDArray[np.uint64]:
        """Edge handles."""
    def faces(self) -> npt.NDArray[np.uint64]:
        """Face handles, by row of ``to_arrays()[1]``."""
    def edge_vertices(self) -> npt.NDArray[np.int64]:
        """The two vertex rows of every edge, ``(k, 2)``, in the order of ``edges()``."""
    def boundary_loops(self) -> list[npt.NDArray[np.int64]]:
        """Each boundary loop as vertex rows in walking order."""
    def adjacency(self) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """``(offsets, neighbours)``: the neighbours of row ``i`` are ``neighbours[offsets[i]:offsets[i+1]]``."""
    def neighbors(self, v: int) -> npt.NDArray[np.uint64]:
        """Neighbour handles of vertex ``v``, counter-clockwise."""
    def position(self, v: int) -> npt.NDArray[np.float64]:
        """Position of vertex ``v``."""
    def edge_endpoints(self, e: int) -> Tuple[int, int]:
        """The two vertex handles of edge ``e``."""
    def find_edge(self, a: int, b: int) -> Optional[int]:
        """The edge joining vertices ``a`` and ``b``, or ``None``."""
    def find_halfedge(self, a: int, b: int) -> Optional[int]:
        """The half-edge from ``a`` to ``b``, or ``None``."""
    def edge_halfedges(self, e: int) -> Tuple[int, int]:
        """The two half-edges of edge ``e``."""
    def halfedge_vertices(self, h: int) -> Tuple[int, int]:
        """``(origin, tip)`` of half-edge ``h``."""
    def is_boundary_edge(self, e: int) -> bool:
        """True when edge ``e`` is on the boundary."""
    def is_boundary_vertex(self, v: int) -> bool:
        """True when vertex ``v`` is on the boundary."""
    def can_flip(self, e: int) -> bool:
        """True when ``flip(e)`` would succeed."""
    def flip(self, e: int) -> None:
        """Flips interior edge ``e``; raises ``FlipError``."""
    def can_split(self, e: int, at: Optional[Sequence[float]] = None) -> bool:
        """True when ``split(e, at)`` would succeed."""
    def split(self, e: int, at: Optional[Sequence[float]] = None) -> int:
        """Splits edge ``e`` (at its midpoint by default); returns the new vertex; raises ``SplitError``."""
    def can_collapse(self, h: int, at: Optional[Sequence[float]] = None) -> bool:
        """True when ``collapse(h, at)`` would succeed."""
    def collapse(self, h: int, at: Optional[Sequence[float]] = None) -> int:
        """Collapses half-edge ``h`` (origin into tip); returns the surviving vertex; raises ``CollapseError``."""
    def inverted_count(self) -> int:
        """Number of inverted or flat faces (planar meshes only)."""

class MeshData:
    """A mesh file's content: points, triangles, lines, their tags and named groups."""

    points: npt.NDArray[np.float64]
    """float64 ``(n, 3)``."""
    triangles: npt.NDArray[np.int64]
    """int64 ``(m, 3)``."""
    triangle_tags: npt.NDArray[np.uint32]
    """One tag per triangle (0 = untagged)."""
    lines: npt.NDArray[np.int64]
    """int64 ``(k, 2)``: 1D elements (boundary lines)."""
    line_tags: npt.NDArray[np.uint32]
    """One tag per line."""
    groups: list[_Group]
    """``(dim, tag, name)`` of every named tag."""
    def __init__(
        self,
        points: _Floats,
        triangles: _Ints,
        *,
        triangle_tags: Optional[_Ints] = None,
        lines: Optional[_Ints] = None,
        line_tags: Optional[_Ints] = None,
        groups: Optional[Sequence[_Group]] = None,
    ) -> None:
        """Checks and assembles the parts; missing tags are 0."""
    @property
    def is_planar(self) -> bool:
        """True when every ``z`` is exactly 0."""

class Deformed:
    """The outcome of ``deform``."""

    points: npt.NDArray[np.float64]
    """The deformed positions ``(n, 2)``."""
    triangles: npt.NDArray[np.int64]
    """The final triangles ``(m, 3)``."""
    report: dict[str, Any]
    """The quality after every step, and "frames" along a path (the CLI's report.json)."""
    success: bool
    """True when no triangle is inverted."""

def read(path: _Path, format: Optional[str] = None) -> MeshData:
    """Reads .obj .gltf .glb .msh .vtk .ply .stl (or ``format``); raises ``IoError``."""

@overload
def write(path: _Path, mesh: MeshData, *, format: Optional[str] = None) -> None: ...
@overload
def write(
    path: _Path,
    mesh: _Floats,
    triangles: _Ints,
    *,
    triangle_tags: Optional[_Ints] = None,
    lines: Optional[_Ints] = None,
    line_tags: Optional[_Ints] = None,
    groups: Optional[Sequence[_Group]] = None,
    format: Optional[str] = None,
) -> None:
    """Writes .obj .gltf .glb .msh .vtk .ply .stl .svg .png (or ``format``) atomically; raises ``IoError``."""

def repair(
    points: _Floats,
    faces: _Ints,
    *,
    weld: Optional[float] = None,
    relative: bool = False,
    non_orientable: str = "remove",
    orient_outward: bool = True,
    collapse_slivers: bool = False,
    fill_holes: bool = False,
    max_hole_edges: Optional[int] = None,
    fair: bool = False,
    remove_self_intersections: Optional[int] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], dict[str, Any]]:
    """Repairs a soup into arrays ``Mesh`` accepts; returns ``(points, faces, report)``."""

def quality(points: _Floats, triangles: _Ints, *, per_triangle: bool = False) -> dict[str, Any]:
    """IMR quality: ``min``, ``avg``, ``rms``, ``max``, ``std``, ``inverted`` (and ``imr`` per triangle)."""

def delaunay(
    points: _Floats,
    triangles: _Ints,
    *,
    keep: Optional[_Ints] = None,
    max_flips_per_edge: int = 100,
) -> Tuple[npt.NDArray[np.int64], dict[str, int]]:
    """Constrained Delaunay flips; returns ``(triangles, {"flips", "remaining"})``."""

@overload
def deform(
    points: MeshData,
    triangles: None = None,
    targets: Optional[Tuple[_Ints, _Floats]] = None,
    *,
    moves: Union[Sequence[Mapping[str, Any]], Mapping[str, Any], None] = None,
    groups: Union[MeshData, Mapping[str, _Ints], None] = None,
    frames: Optional[int] = None,
    adapt: bool = True,
    optimizer: str = "fast",
    steps: Sequence[int] = (1, 2, 3, 4),
    isotropic: bool = False,
    alpha: Optional[float] = None,
    beta: Optional[float] = None,
    progress: Optional[Callable[[dict[str, Any]], object]] = None,
) -> Deformed: ...
@overload
def deform(
    points: _Floats,
    triangles: _Ints,
    targets: Optional[Tuple[_Ints, _Floats]] = None,
    *,
    moves: Union[Sequence[Mapping[str, Any]], Mapping[str, Any], None] = None,
    groups: Union[MeshData, Mapping[str, _Ints], None] = None,
    frames: Optional[int] = None,
    adapt: bool = True,
    optimizer: str = "fast",
    steps: Sequence[int] = (1, 2, 3, 4),
    isotropic: bool = False,
    alpha: Optional[float] = None,
    beta: Optional[float] = None,
    progress: Optional[Callable[[dict[str, Any]], object]] = None,
) -> Deformed:
    """The four-step deformation (FEMWARP, untangling, swaps, smoothing) of ``halfmesh-deform``.

    ``frames`` follows the motion along its path (all four steps per frame,
    splits and collapses holding the density when ``adapt``); a single step
    that leaves triangles inverted falls back to the path."""

def from_meshio(mesh: Any) -> MeshData:
    """A ``MeshData`` from a ``meshio.Mesh`` (triangles, lines, gmsh:physical tags, field_data groups)."""

@overload
def to_meshio(mesh: MeshData) -> Any: ...
@overload
def to_meshio(
    mesh: _Floats,
    triangles: _Ints,
    *,
    triangle_tags: Optional[_Ints] = None,
    lines: Optional[_Ints] = None,
    line_tags: Optional[_Ints] = None,
    groups: Optional[Sequence[_Group]] = None,
) -> Any:
    """A ``meshio.Mesh`` from a ``MeshData`` or from points and triangles."""
