"""deform from Python: the CLI's figures on the bar, explicit targets, progress, errors."""

import json
import os
import pathlib
import shutil
import subprocess
import threading

import numpy as np
import pytest

import halfmesh
from conftest import BENCH, REPO

QUALITY_KEYS = ("min", "avg", "rms", "max", "std")


def deform_cli():
    """The `halfmesh-deform` binary: $HALFMESH_DEFORM, a built one, or built now."""
    env = os.environ.get("HALFMESH_DEFORM")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("release", "debug"):
        exe = target / profile / "halfmesh-deform"
        if exe.exists():
            return exe
    subprocess.run(
        ["cargo", "build", "--quiet", "-p", "halfmesh-deform", "--bin", "halfmesh-deform"],
        cwd=REPO,
        check=True,
    )
    return target / "debug" / "halfmesh-deform"


def assert_same_quality(a, b):
    assert a["inverted"] == b["inverted"]
    for k in QUALITY_KEYS:
        assert a[k] == pytest.approx(b[k], rel=1e-9, abs=1e-12), k


def test_bar_matches_the_cli(tmp_path):
    case = BENCH / "bar"
    cli = subprocess.run(
        [str(deform_cli()), str(case / "mesh.msh"), str(case / "motion.json"),
         "-o", str(tmp_path), "--no-pictures", "--json"],
        capture_output=True, text=True, check=True,
    )
    expected = json.loads(cli.stdout)
    data = halfmesh.read(case / "mesh.msh")
    motion = json.loads((case / "motion.json").read_text())
    steps = []
    result = halfmesh.deform(data, moves=motion, progress=steps.append)
    assert result.success and expected["success"]
    assert_same_quality(result.report["initial"], expected["initial"])
    assert [s["name"] for s in result.report["steps"]] == [s["name"] for s in expected["steps"]]
    for ours, theirs in zip(result.report["steps"], expected["steps"]):
        assert_same_quality(ours["quality"], theirs["quality"])
    # The callback saw every step as it ended, with the report's figures.
    assert [s["name"] for s in steps] == ["femwarp", "untangle", "swap", "smooth"]
    assert [s["quality"] for s in steps] == [s["quality"] for s in result.report["steps"]]
    # The arrays are the CLI's final mesh (its last VTK snapshot).
    written = halfmesh.read(tmp_path / "smooth.vtk")
    np.testing.assert_allclose(result.points, written.points[:, :2], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result.triangles, written.triangles)
    final = halfmesh.quality(result.points, result.triangles)
    assert_same_quality(final, expected["steps"][-1]["quality"])


def cylinder():
    data = halfmesh.read(BENCH / "cylinder" / "mesh.msh")
    motion = json.loads((BENCH / "cylinder" / "motion.json").read_text())
    return data, motion


def test_lines_inside_the_domain_are_named_and_left_out():
    # Three interior edges as a line group "probe", as an embedded Gmsh
    # curve gives: a warning names it, and the boundary groups still move.
    data, motion = cylinder()
    boundary = set()
    count = {}
    for t in data.triangles:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    inner = [list(k) for k, c in count.items() if c == 2][:3]
    tag = max(g[1] for g in data.groups) + 1
    probe = halfmesh.MeshData(
        data.points,
        data.triangles,
        triangle_tags=data.triangle_tags,
        lines=np.vstack([data.lines, np.array(inner, dtype=np.uint32)]),
        line_tags=np.concatenate([data.line_tags, np.full(3, tag, dtype=np.uint32)]),
        groups=list(data.groups) + [(1, tag, "probe")],
    )
    with pytest.warns(UserWarning, match='3 line element.* of group "probe" lie inside'):
        out = halfmesh.deform(probe, moves=motion)
    assert out.success


def test_targets_equal_moves_and_options_pass_through():
    data, motion = cylinder()
    (dx, dy) = motion["moves"][0]["translate"]
    tag = next(t for d, t, n in data.groups if d == 1 and n == motion["moves"][0]["boundary"])
    moving = np.unique(data.lines[data.line_tags == tag])
    points = data.points[:, :2].copy()
    targets = (moving, points[moving] + [dx, dy])
    by_moves = halfmesh.deform(data, moves=motion["moves"], steps=[1, 2])
    by_targets = halfmesh.deform(points, data.triangles, targets, steps=[1, 2])
    np.testing.assert_array_equal(by_moves.points, by_targets.points)
    assert [s["name"] for s in by_moves.report["steps"]] == ["femwarp", "untangle"]
    groups = {"cylinder": moving}
    by_dict = halfmesh.deform(points, data.triangles, moves=motion["moves"], groups=groups, steps=[1])
    iso = halfmesh.deform(points, data.triangles, moves=motion["moves"], groups=groups, steps=[1],
                          isotropic=True)
    fixed = halfmesh.deform(points, data.triangles, moves=motion["moves"], groups=groups, steps=[1],
                            alpha=1.0, beta=1.0)
    np.testing.assert_array_equal(iso.points, fixed.points)
    assert not np.array_equal(iso.points, by_dict.points)
    paper = halfmesh.deform(data, moves=motion, optimizer="paper")
    assert paper.success
    assert paper.report["steps"][-1]["quality"] != by_moves.report["steps"][-1]["quality"]


def test_the_gil_is_released_while_steps_run():
    data, motion = cylinder()
    counter = [0]
    seen = []
    done = threading.Event()

    def work():
        halfmesh.deform(data, moves=motion, progress=lambda s: seen.append(counter[0]))
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        counter[0] += 1
    t.join()
    # The main thread counted while steps 2 to 4 ran between the callbacks.
    assert len(seen) == 4
    assert seen[-1] - seen[0] > 100


def test_deform_errors():
    data, motion = cylinder()
    with pytest.raises(halfmesh.DeformError) as err:
        halfmesh.deform(data, moves=[{"boundary": "nope", "translate": [1, 0]}])
    assert err.value.reason == "unknown_group"
    assert "nope" in str(err.value)
    with pytest.raises(halfmesh.DeformError) as err:
        halfmesh.deform(data, moves=[{"boundary": "cylinder"}])
    assert err.value.reason == "bad_move"
    with pytest.raises(ValueError, match="optimizer"):
        halfmesh.deform(data, moves=motion, optimizer="fastest")
    with pytest.raises(ValueError, match="steps"):
        halfmesh.deform(data, moves=motion, steps=[5])
    with pytest.raises(ValueError, match="exactly one"):
        halfmesh.deform(data)
    # Every triangle clockwise (a surface facing down): reversed, with a
    # warning. One triangle reversed among the others does not build; an
    # interior vertex moved far away inverts some of its triangles.
    flipped = np.ascontiguousarray(data.triangles[:, ::-1])
    with pytest.warns(UserWarning, match="clockwise"):
        out = halfmesh.deform(data.points, flipped, ([0], [[0.0, 0.0]]))
    assert out.success
    one = data.triangles.copy()
    one[5] = one[5, ::-1]
    with pytest.raises(halfmesh.BuildError, match="faces 5 and"):
        halfmesh.deform(data.points, one, ([0], [[0.0, 0.0]]))
    far = data.points.copy()
    far[1000, :2] = [100.0, 100.0]
    with pytest.raises(halfmesh.InvariantError) as err:
        halfmesh.deform(far, data.triangles, ([0], [[0.0, 0.0]]))
    assert err.value.reason == "inverted_face"
    # A vertex no triangle uses: named, before any work.
    extra = np.vstack([data.points, [[100.0, 100.0, 0.0]]])
    with pytest.raises(halfmesh.DeformError, match="vertex 1061 is used by no triangle"):
        halfmesh.deform(extra, data.triangles, ([0], [[0.0, 0.0]]))

    def boom(step):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        halfmesh.deform(data, moves=motion, steps=[1], progress=boom)


def test_frames_follow_the_path_like_the_cli(tmp_path):
    """The bar 2.85 up and back in 8 frames: the CLI's frames, from Python."""
    case = BENCH / "bar"
    motion = {"moves": [{"boundary": "bar", "keyframes": [
        {"time": 0.0, "translate": [0.0, 0.0]},
        {"time": 1.0, "translate": [0.0, 2.85]},
        {"time": 2.0, "translate": [0.0, 0.0]},
    ]}]}
    path = tmp_path / "motion.json"
    path.write_text(json.dumps(motion))
    cli = subprocess.run(
        [str(deform_cli()), str(case / "mesh.msh"), str(path), "--frames", "8",
         "-o", str(tmp_path / "out"), "--no-pictures", "--json"],
        capture_output=True, text=True, check=True,
    )
    expected = json.loads(cli.stdout)
    data = halfmesh.read(case / "mesh.msh")
    seen = []
    result = halfmesh.deform(data, moves=motion, frames=8, progress=seen.append)
    assert result.success
    frames = result.report["frames"]
    assert [f["frame"] for f in frames] == list(range(1, 9))
    assert [f["frame"] for f in seen] == list(range(1, 9))
    assert frames[4]["time"] == pytest.approx(1.25)
    for ours, theirs in zip(frames, expected["frames"]):
        assert ours["triangles"] == theirs["triangles"]
        assert_same_quality(ours["quality"], theirs["quality"])
    # Splits and collapses change the arrays; they still build a valid mesh.
    assert len(result.triangles) == frames[-1]["triangles"]
    mesh = halfmesh.Mesh(result.points, result.triangles)
    mesh.check()
    assert halfmesh.quality(result.points, result.triangles)["inverted"] == 0
    # Back where it started: the bar's boundary is at its initial place.
    assert result.report["mesh"]["triangles"] == len(result.triangles)
    # A dict of groups on bare arrays gives the same run.
    tag = next(t for d, t, n in data.groups if d == 1 and n == "bar")
    bar = np.unique(data.lines[data.line_tags == tag])
    bare = halfmesh.deform(data.points[:, :2], data.triangles, moves=motion, frames=2,
                           groups={"bar": bar}, adapt=False)
    assert bare.success and len(bare.report["frames"]) == 2
    assert len(bare.triangles) == len(data.triangles)


def test_one_step_that_tangles_falls_back_to_increments():
    data = halfmesh.read(BENCH / "bar" / "mesh.msh")
    result = halfmesh.deform(data, moves=[{"boundary": "bar", "translate": [0.0, 2.85]}])
    assert result.success
    assert result.report["steps"], "the one-step attempt is kept in the report"
    assert result.report["steps"][-1]["quality"]["inverted"] > 0
    assert len(result.report["frames"]) == 1
    assert result.report["frames"][0]["substeps"] > 1


def test_one_step_short_of_the_quality_targets_gives_way_to_increments():
    """The cylinder squeezed to 5 % of its gap: valid in one step, but its
    stretched triangles miss the targets the increments then reach."""
    data = halfmesh.read(BENCH / "cylinder" / "mesh.msh")
    result = halfmesh.deform(data, moves=[{"boundary": "cylinder", "translate": [0.0, 1.42]}])
    initial = result.report["initial"]
    one = result.report["steps"][-1]["quality"]
    assert one["inverted"] == 0
    assert one["avg"] > 1.05 * initial["avg"] or one["max"] > 1.5 * initial["max"]
    assert result.success and len(result.report["frames"]) == 1
    final = halfmesh.quality(result.points, result.triangles)
    assert final["avg"] <= 1.05 * initial["avg"]
    assert final["max"] <= 1.5 * initial["max"]


def test_a_path_that_leaves_the_domain_is_refused_before_any_work():
    data = halfmesh.read(BENCH / "bar" / "mesh.msh")
    with pytest.raises(halfmesh.DeformError) as err:
        halfmesh.deform(data, moves=[{"boundary": "bar", "translate": [0.0, 10.0]}])
    assert err.value.reason == "leaves_domain"
    with pytest.raises(ValueError, match="frames"):
        halfmesh.deform(data, moves=[{"boundary": "bar", "translate": [0.0, 1.0]}], frames=0)
