"""Shared fixtures: one scene and one episode's walk, loaded once for the whole run."""

import os

import pytest

import tlo2m


def require_all() -> bool:
    """CI sets TLO2M_REQUIRE_ALL: a test whose optional input is missing fails there instead of
    skipping (as the Rust tests do)."""
    return bool(os.environ.get("TLO2M_REQUIRE_ALL"))


def skip_or_fail(reason: str) -> None:
    if require_all():
        pytest.fail(f"{reason} (TLO2M_REQUIRE_ALL is set)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def scene():
    return tlo2m.Scene.load("house:test/0")


@pytest.fixture(scope="session")
def walk(scene):
    """Episode 0 of the benchmark's first test house: the walk, its views, and its memory."""
    seed = tlo2m.episode_seed(0, 0, 0)
    episode = tlo2m.Episode.sample(scene, seed)
    views = [scene.observe(tuple(p), seed=0) for p in episode.poses]
    builder = tlo2m.MemoryBuilder("tlo2m")
    for k, view in enumerate(views):
        builder.observe(view)
        bumped = episode.collided[k + 1] if k + 1 < len(episode.collided) else False
        builder.moved(episode.actions[k], bumped)
    return episode, views, builder.finish()
