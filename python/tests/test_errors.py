"""The exception tree, each exception provoked by a real input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import probesim
from probesim import psm


def test_tree() -> None:
    for cls in (
        probesim.SceneError,
        probesim.SimulationDiverged,
        probesim.InvalidHandle,
        probesim.KinematicsError,
        probesim.RecordingError,
        probesim.InvalidArgument,
    ):
        assert issubclass(cls, probesim.ProbesimError)
    assert issubclass(probesim.ProbesimError, Exception)
    assert issubclass(probesim.InvalidHandle, KeyError)
    assert issubclass(probesim.InvalidArgument, ValueError)


def test_scene_error_is_located(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "bodies: [BODY box]\n"
        "joints: []\n"
        "BODY box:\n"
        "  name: box\n"
        "  mass: heavy\n"
    )
    with pytest.raises(probesim.SceneError) as info:
        probesim.World.from_adf(bad)
    e = info.value
    assert e.path == str(bad)
    # `heavy` starts at line 5, column 9 (1-based).
    assert (e.line, e.column) == (5, 9)
    assert e.kind == "WrongType"
    assert "mass" in (e.key_path or "")
    assert f"{bad}:5:9" in str(e)


def test_scene_error_for_a_missing_file(tmp_path: Path) -> None:
    with pytest.raises(probesim.SceneError) as info:
        probesim.World.from_adf(tmp_path / "nope.yaml")
    assert info.value.kind == "Io"


def test_invalid_handle(thesis_files: list[Path]) -> None:
    world = probesim.World.from_adf(thesis_files)
    with pytest.raises(probesim.InvalidHandle):
        world.get_obj_handle("psm/nosuchlink")
    with pytest.raises(KeyError):
        world.get_soft_body("psm/baselink")
    base = world.get_obj_handle("psm/baselink")
    with pytest.raises(probesim.InvalidHandle):
        base.set_joint_pos(99, 0.0)
    with pytest.raises(probesim.InvalidHandle):
        base.get_joint_pos("no-such-joint")
    # The thesis's original PSM file has no `enable feedback` joint: no sensor to read.
    with pytest.raises(probesim.InvalidHandle, match="feedback"):
        world.get_obj_handle("psm/toolrolllink").get_force()


def test_invalid_arguments(thesis_files: list[Path]) -> None:
    with pytest.raises(probesim.InvalidArgument):
        probesim.World.from_adf(thesis_files, dt=0.0)
    with pytest.raises(ValueError):
        probesim.World.from_adf([])
    world = probesim.World.from_adf(thesis_files)
    with pytest.raises(probesim.InvalidArgument):
        world.get_obj_handle("psm/baselink").set_joint_pos(0, float("nan"))
    with pytest.raises(probesim.InvalidArgument):
        psm.fk([0.0, 0.0])
    with pytest.raises(probesim.InvalidArgument):
        psm.ik(np.ones((4, 4)))


def test_simulation_diverged() -> None:
    world = probesim.World.thesis_scene("cloth")
    name = next(n for n in world.get_obj_names() if "cloth" in n.lower())
    cloth = world.get_soft_body(name)
    corner = cloth.pinned_nodes[0]
    # Teleporting a pinned corner 100 m away stretches its links far past any stable state:
    # their neighbours are flung faster than the solver's 100 m/s divergence limit.
    cloth.pin(corner, cloth.positions[corner] + np.array([100.0, 0.0, 0.0]))
    with pytest.raises(probesim.SimulationDiverged) as info:
        world.step(50)
    assert info.value.time >= 0.0
    assert isinstance(info.value.body, str)


def test_pinning_a_free_node_is_refused() -> None:
    world = probesim.World.thesis_scene("cloth")
    name = next(n for n in world.get_obj_names() if "cloth" in n.lower())
    cloth = world.get_soft_body(name)
    free = next(i for i in range(cloth.num_nodes) if i not in set(cloth.pinned_nodes))
    with pytest.raises(probesim.InvalidArgument, match="not pinned"):
        cloth.pin(free, [0.0, 0.0, 0.0])
    with pytest.raises(probesim.InvalidHandle):
        cloth.pin(cloth.num_nodes, [0.0, 0.0, 0.0])


def test_kinematics_error() -> None:
    # The RCM itself: the shaft direction is undefined there.
    with pytest.raises(probesim.KinematicsError):
        psm.probe_ik([0.0, 0.0, 0.0])
    far = np.eye(4)
    far[:3, 3] = [0.0, 0.0, -5.0]
    with pytest.raises(probesim.KinematicsError):
        psm.ik(far)


def test_recording_error(tmp_path: Path, thesis_files: list[Path]) -> None:
    world = probesim.World.from_adf(thesis_files)
    with pytest.raises(probesim.RecordingError):
        world.record(tmp_path / "no-such-dir" / "out.mcap")
