"""What a cycle reads for the drafter: the folded experiences behind refuted rules."""

from __future__ import annotations

from sqlalchemy import select

from service.models import Experience, Rule
from service.operations.cycle_reading import read
from service.repositories.experiences import ExperienceRepository
from service.repositories.spaces import SpaceRepository
from tests.conftest import Api, experience


def test_the_folded_experiences_of_refuted_rules_actions_are_read(api: Api) -> None:
    api.space("lab")
    batch = [experience(n, action="pick", success=n % 2 == 0) for n in range(6)]
    batch += [experience(6 + n, action="insert") for n in range(3)]
    assert api.post("/v1/spaces/lab/experiences", json={"experiences": batch}).status_code in (
        200,
        201,
    )
    assert api.post("/v1/spaces/lab/consolidate").status_code == 200
    database = api.client.app.state.runtime.database  # type: ignore[attr-defined]
    with database.unit_of_work() as session:
        space = SpaceRepository(session).by_name("lab")
        assert space is not None
        rows = ExperienceRepository(session)
        ids = sorted(session.scalars(select(Experience.id).where(Experience.space_id == space.id)))
        session.add(
            Rule(
                id="r-refuted",
                space_id=space.id,
                tier="hypothesis",
                status="refuted",
                pinned=False,
                type="AVOID",
                statement="Avoid pick.",
                actions=["pick"],
                when={},
                expect="failure",
                arms=[],
                fingerprint="f" * 64,
                confidence=0.3,
                importance=1.0,
                recent=[],
                evidence_ids=[],
                reinforced_episode=0,
            )
        )
        session.flush()
        # Picks 0-3 and one insert were folded in earlier cycles (into some principle).
        rows.fold(space.id, "r-refuted", [*ids[:4], ids[6]])
    with database.unit_of_work(write=False) as session:
        space = SpaceRepository(session).by_name("lab")
        assert space is not None
        snapshot = read(session, space)
    # Only what refuted pick rules may have been refuted by: folded picks, each once.
    assert sorted(c.id for c in snapshot.aside) == ids[:4]
    assert {c.action_type for c in snapshot.aside} == {"pick"}
    assert [c.success for c in snapshot.aside] == [True, False, True, False]
