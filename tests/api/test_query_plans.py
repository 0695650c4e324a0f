"""A record's reinforcement reads and counts its principles by primary key: with the space in
the WHERE clause SQLite walked an index of every rule of the space, once per request."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from sqlalchemy import create_engine, event
from sqlalchemy.engine import Engine

from service.settings import Settings
from tests.conftest import Api, experience


@pytest.fixture
def statements() -> Iterator[list[tuple[str, Any]]]:
    seen: list[tuple[str, Any]] = []

    def note(_conn: Any, _cursor: Any, statement: str, parameters: Any, *_: Any) -> None:
        seen.append((statement, parameters))

    event.listen(Engine, "before_cursor_execute", note)
    yield seen
    event.remove(Engine, "before_cursor_execute", note)


def test_reinforcement_finds_its_principles_by_primary_key(
    api: Api, app_settings: Settings, statements: list[tuple[str, Any]]
) -> None:
    if not app_settings.database_url.startswith("sqlite"):
        pytest.skip("the query plan checked is SQLite's")
    api.space("lab")
    # Thirty principles that all anticipate the failure below (a single id in the IN list
    # would be an equality, which SQLite looks up by key in any case).
    principles = [
        {"type": "AVOID", "statement": f"Inserting with k{i} set fails.", "actions": ["insert"],
         "when": {"key": f"k{i}", "op": "eq", "value": 1}, "expect": "failure"}
        for i in range(30)
    ]  # fmt: skip
    assert api.post("/v1/spaces/lab/import", json={"principles": principles}).status_code == 200
    statements.clear()
    state = {"action_type": "insert", **{f"k{i}": 1 for i in range(30)}}
    body = experience(1, state=state, success=False)
    response = api.post("/v1/spaces/lab/experiences", json=body)
    assert response.status_code == 201, response.text
    assert response.json()["rho"] == 1.0
    assert len(response.json()["active_rules"]) == 30
    reads = [s for s in statements if "rules.reinforced_episode" in s[0] and "SELECT" in s[0]]
    counts = [s for s in statements if s[0].startswith("UPDATE rules SET reinforcements")]
    assert reads
    assert counts
    engine = create_engine(app_settings.database_url)
    with engine.connect() as connection:
        for statement, parameters in (reads[-1], counts[-1]):
            plan = connection.exec_driver_sql(
                "EXPLAIN QUERY PLAN " + statement, parameters
            ).fetchall()
            details = " ".join(str(row[-1]) for row in plan)
            assert "sqlite_autoindex_rules_1 (id=?)" in details, (statement, details)
    engine.dispose()
