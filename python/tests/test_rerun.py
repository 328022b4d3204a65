"""tlo2m.rerun: an episode logged to an .rrd file that Rerun's own reader verifies and prints."""

import shutil
import subprocess

import pytest

from conftest import skip_or_fail


def test_log_episode_writes_a_recording_rerun_reads(scene, tmp_path):
    try:
        import rerun  # noqa: F401
    except ImportError:
        skip_or_fail("rerun-sdk is not installed")
    import tlo2m
    from tlo2m.rerun import log_episode

    path = tmp_path / "episode.rrd"
    seed = tlo2m.episode_seed(0, 0, 1)
    outcome = log_episode(scene, seed, path=str(path))
    assert path.stat().st_size > 10_000
    assert outcome["steps"] > 0 and outcome["stop_reason"] is not None
    cli = shutil.which("rerun")
    if cli is None:
        skip_or_fail("the rerun command (shipped with rerun-sdk) is not on PATH")
    subprocess.run([cli, "rrd", "verify", str(path)], check=True, capture_output=True)
    printed = subprocess.run([cli, "rrd", "print", "--verbose", str(path)], check=True, capture_output=True, text=True)
    text = printed.stdout + printed.stderr
    for entity in ("/plan/image", "/plan/true", "/plan/believed", "/camera/rgb", "/camera/depth", "/nodes/0/occupancy", "/agent/events"):
        assert entity in text, f"{entity} not in the recording"
