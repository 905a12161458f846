"""The exception classes of halfmesh (compiled into the extension module)."""


class HalfmeshError(Exception):
    """Base class of every halfmesh error.

    Attributes:
        reason: the kind of failure, the Rust error variant in snake_case
            (for example ``"not_convex"`` or ``"non_manifold_edge"``).
        element: what it is about, as ``(kind, index)`` (for example
            ``("face", 12)`` or ``("edge", 4294967301)``), or ``None``.
    """

    reason: str = ""
    element: object = None


class BuildError(HalfmeshError, ValueError):
    """The arrays do not form a valid half-edge mesh; ``element`` names the face or vertex."""


class InvariantError(HalfmeshError):
    """``Mesh.check`` found a broken invariant (for example an inverted face)."""


class FlipError(HalfmeshError):
    """An edge flip was refused; the mesh is unchanged."""


class SplitError(HalfmeshError):
    """An edge split was refused; the mesh is unchanged."""


class CollapseError(HalfmeshError):
    """A half-edge collapse was refused; the mesh is unchanged."""


class IoError(HalfmeshError, OSError):
    """A file could not be read or written.

    Attributes:
        path: the file.
        line: the 1-based line the problem is on, when the format has lines.
    """

    path: str = ""
    line: object = None


class RepairError(HalfmeshError, ValueError):
    """Input that repair cannot turn into a mesh (non-finite coordinates, bad indices...)."""


class DeformError(HalfmeshError):
    """The deformation could not run (bad motion, unknown group, failed solve)."""


class InternalError(HalfmeshError, RuntimeError):
    """A defect inside halfmesh (a Rust panic), caught before it could abort Python."""
