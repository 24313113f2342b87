"""The sample drive shipped in bags/samples/ opens with rosbags, mcap and eco-bag, as a user who
has not driven yet would open it (no ROS graph needed)."""

import importlib.util
from pathlib import Path

import pytest
import yaml

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)

SAMPLE = Path(__file__).resolve().parents[2] / "bags" / "samples" / "udds_first_120s"


def test_sample_bag_opens_with_rosbags_mcap_and_eco_bag():
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    meta = yaml.safe_load((SAMPLE / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}

    with AnyReader([SAMPLE]) as r:          # rosbags: types from the embedded ros2msg schemas
        seen = {c.topic: 0 for c in r.connections}
        last = None
        for c, _, raw in r.messages(connections=[c for c in r.connections if c.topic == "/dashboard"]):
            last = r.deserialize(raw, c.msgtype)
        for c in r.connections:
            seen[c.topic] = c.msgcount
    assert seen == counts
    assert last is not None and last.distance_m == pytest.approx(1067, abs=5)   # 120 s of UDDS

    with open(next(SAMPLE.glob("*.mcap")), "rb") as f:
        summary = make_reader(f).get_summary()
    assert sum(summary.statistics.channel_message_counts.values()) == sum(counts.values())

    r = rosproc.run("eco-bag", "info", str(SAMPLE))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "sha256" in r.stdout and "(matches its content)" in r.stdout
    assert "L/100 km" in r.stdout
    assert (SAMPLE / "drive.png").stat().st_size > 10_000


def test_sample_bag_still_re_simulates_identically():
    """Replay is exact across revisions: the current code re-simulates the sample's drive from the
    bag alone to the same bits. A deliberate change of the models breaks this; then record the
    sample again (bags/README.md)."""
    r = rosproc.run("eco-bag", "verify", str(SAMPLE), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    # the whole 120 s: 24 000 steps of the 5 ms default step
    assert r.stdout.startswith("identical: ") and "over steps 0..24000" in r.stdout
