"""World.record: an MCAP file read back with the `mcap` package."""

from __future__ import annotations

import gc
from pathlib import Path

from mcap.reader import make_reader

import probesim


def _topics(path: Path) -> dict[str, str]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        return {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}


def test_record_writes_foxglove_channels(tmp_path: Path) -> None:
    world = probesim.World.thesis_scene("sponge")
    out = tmp_path / "run.mcap"
    world.record(out, scene_hz=30.0)
    world.step(200)
    assert world.stop_recording() == str(out)
    topics = _topics(out)
    assert topics["/tf"] == "foxglove.FrameTransform"
    assert topics["/scene"] == "foxglove.SceneUpdate"
    assert "/psm/joint_states" in topics and "/psm/tip/wrench" in topics
    with open(out, "rb") as f:
        reader = make_reader(f)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        # /tf is written every step (the initial sample plus 200 steps), at least one moving
        # body each time.
        tf = sum(1 for _ in reader.iter_messages(topics=["/tf"]))
    assert metadata["probesim"]["seed"] == "0"
    assert tf >= 201


def test_dropping_the_world_finishes_the_file(tmp_path: Path, thesis_files: list[Path]) -> None:
    out = tmp_path / "dropped.mcap"
    world = probesim.World.from_adf(thesis_files)
    world.record(out)
    world.step(20)
    del world
    gc.collect()
    assert "/tf" in _topics(out)
