"""`keyframes.sweep`: files nobody refers to go (orphans of failed writes once idle, the
folders of deleted spaces); a file a writer is about to refer to never stays lost."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import pytest

from service.db.engine import build_engine
from service.db.session import Database
from service.jobs.keyframes import sweep
from service.settings import Settings
from service.storage.keyframes import KeyframeStore
from tests.conftest import Api, experience
from tests.images import keyframe_name, png_base64


def _post(api: Api, n: int, data: str) -> Any:
    body = experience(n, observation={"keyframes": [{"role": "before", "data": data}]})
    return api.post("/v1/spaces/lab/experiences", json=body)


def _aged(path: Path, seconds: float) -> None:
    then = time.time() - seconds
    os.utime(path, (then, then))


def test_the_sweep_removes_orphans_once_idle_and_dead_folders(
    api: Api, app_settings: Settings
) -> None:
    api.space()
    assert _post(api, 1, png_base64(1)).status_code == 201
    store = KeyframeStore(app_settings.keyframe_dir)
    folder = next(p for p in app_settings.keyframe_dir.iterdir() if p.is_dir())
    used = folder / keyframe_name(png_base64(1))
    old_orphan = folder / ("a" * 64 + ".png")
    new_orphan = folder / ("b" * 64 + ".png")
    stale_temporary = folder / f".{'c' * 64}.png.x1y2.tmp"
    for path in (old_orphan, new_orphan, stale_temporary):
        path.write_bytes(b"left by a write that never committed")
    for path in (used, old_orphan, stale_temporary):
        _aged(path, 7200)
    dead = app_settings.keyframe_dir / "999"
    dead.mkdir()
    (dead / ("d" * 64 + ".png")).write_bytes(b"of a deleted space")
    database = Database(build_engine(app_settings))
    try:
        swept = sweep(database, store, orphan_seconds=3600)
    finally:
        database.dispose()
    assert (swept.spaces, swept.adopted, swept.removed) == (1, 1, 1)
    assert sorted(p.name for p in folder.iterdir()) == sorted([used.name, new_orphan.name])
    assert not dead.exists()
    assert api.get(f"/v1/spaces/lab/keyframes/{used.name}").status_code == 200


def test_a_file_swept_between_a_writers_read_and_write_is_put_back(
    api: Api, app_settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    from service.operations import keyframes, recording
    from service.repositories.experiences import ExperienceRepository

    api.space()
    image = png_base64(4)
    first = _post(api, 1, image).json()["id"]
    database = Database(build_engine(app_settings))
    store = KeyframeStore(app_settings.keyframe_dir)
    reading = recording._prepare

    def collected_meanwhile(*args: Any, **kwargs: Any) -> Any:
        prepared = reading(*args, **kwargs)  # the file is there, and touched
        # ... and now the only experience that used it is collected, and the file swept.
        with database.unit_of_work() as session:
            rows = ExperienceRepository(session)
            keyframes.release(session, prepared.space.id, rows.observations([first]))
            rows.delete_ids([first])
        keyframes.release_unreferenced(database, store)
        assert not any(p.name == keyframe_name(image) for p in store.root.rglob("*.png"))
        return prepared

    monkeypatch.setattr(recording, "_prepare", collected_meanwhile)
    try:
        assert _post(api, 2, image).status_code == 201
    finally:
        database.dispose()
    [kept] = api.get("/v1/spaces/lab/experiences").json()["items"]
    uri = kept["observation"]["keyframes"][0]["uri"]
    assert api.get(uri).status_code == 200
