"""A cycle that fails halfway leaves memory as it was before the cycle."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, text

from service.app import create_app
from service.operations import consolidation
from service.settings import Settings
from tests.conftest import Api
from tests.synthetic import World, play

TABLES = ("rules", "experiences", "spaces", "rule_history", "consolidation_reports")


def snapshot(settings: Settings) -> dict[str, Any]:
    engine = create_engine(settings.resolved_database_url())
    with engine.connect() as connection:
        taken = {
            table: sorted(
                map(tuple, connection.execute(text(f"SELECT * FROM {table}")).all()), key=repr
            )
            for table in TABLES
        }
    engine.dispose()
    return taken


@pytest.mark.parametrize("stage", ["_store_drafts", "collect_episodic", "mark_consolidated"])
def test_a_failure_mid_cycle_changes_nothing(
    api: Api, app_settings: Settings, stage: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    api.space("syn")
    world = World(seed=3)
    for episode in range(6):
        play(api, "syn", world, episode)
    play(api, "syn", world, 6, consolidate=False)  # pending work: attribution, drafts, folds
    before = snapshot(app_settings)

    def explode(*_: object, **__: object) -> None:
        raise RuntimeError("power cut")

    if stage == "mark_consolidated":
        monkeypatch.setattr(consolidation.SpaceRepository, stage, explode)
    else:
        monkeypatch.setattr(consolidation, stage, explode)
    with TestClient(create_app(app_settings), raise_server_exceptions=False) as fragile:
        failed = fragile.post(
            "/v1/spaces/syn/consolidate", headers={"Authorization": f"Bearer {api.key}"}
        )
    assert failed.status_code == 500
    assert failed.json() == {"detail": "internal error"}
    assert snapshot(app_settings) == before
    monkeypatch.undo()
    report = api.post("/v1/spaces/syn/consolidate").json()
    assert report["details"]["rules_judged"] > 0
    assert snapshot(app_settings) != before
