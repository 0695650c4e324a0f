"""Hypotheses and principles share one set of routes, built once per tier."""

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response, status

from service.api.bodies import CheckedBodies
from service.api.deps import Cursor, IfMatch, Limit, PrincipalDep, WorkDep, errors
from service.operations import rules
from service.schemas.common import Page
from service.schemas.rule import RuleChangeRead, RuleCreate, RuleRead, RuleUpdate

ActionFilter = Annotated[str | None, Query(max_length=100)]
Sort = Literal["created", "confidence", "support", "contradict", "updated"]


def tier_router(
    tier: Literal["hypothesis", "principle"], plural: str, statuses: tuple[str, ...]
) -> APIRouter:
    router = APIRouter(
        prefix="/v1/spaces/{space}/" + plural, tags=[plural], route_class=CheckedBodies
    )
    noun = plural[:-1].capitalize() if tier == "principle" else "Hypothesis"
    many = plural.capitalize()
    Status = Literal[statuses]  # type: ignore[valid-type]  # noqa: N806  (resolved at runtime)

    @router.get("", operation_id=f"list{many}", responses=errors(403, 404))
    def list_rules(
        space: str,
        work: WorkDep,
        who: PrincipalDep,
        status: Status | None = None,
        action_type: ActionFilter = None,
        cursor: Cursor = None,
        limit: Limit = 100,
        sort: Sort = "created",
    ) -> Page[RuleRead]:
        """Rules in the order `sort` names, across pages: oldest first, or by confidence, support,
        contradictions or last change, largest first. A cursor resumes the order it came from."""
        with work as db:
            return rules.page(db, who, space, tier, status, action_type, cursor, limit, sort)

    @router.post(
        "",
        status_code=status.HTTP_201_CREATED,
        operation_id=f"create{noun}",
        responses=errors(403, 404, 409),
    )
    def create_rule(
        space: str, body: RuleCreate, work: WorkDep, who: PrincipalDep, response: Response
    ) -> RuleRead:
        with work as db:
            rule = rules.create(db, who, space, tier, body)
            response.headers["ETag"] = rules.etag(rule)
            return rules.read(rule)

    @router.get("/{rule_id}", operation_id=f"get{noun}", responses=errors(403, 404))
    def get_rule(
        space: str, rule_id: str, work: WorkDep, who: PrincipalDep, response: Response
    ) -> RuleRead:
        with work as db:
            rule = rules.get(db, who, space, tier, rule_id)
            response.headers["ETag"] = rules.etag(rule)
            return rules.detail(db, rule)

    @router.patch("/{rule_id}", operation_id=f"update{noun}", responses=errors(403, 404, 409, 412))
    def update_rule(
        space: str,
        rule_id: str,
        body: RuleUpdate,
        work: WorkDep,
        who: PrincipalDep,
        response: Response,
        if_match: IfMatch = None,
    ) -> RuleRead:
        """Change fields, or move the rule: a hypothesis to `promoted` becomes a principle, a
        principle to `testing` goes back to working memory, `retired` stops serving it."""
        with work as db:
            rule = rules.update(db, who, space, tier, rule_id, body, if_match)
            response.headers["ETag"] = rules.etag(rule)
            return rules.read(rule)

    @router.delete(
        "/{rule_id}",
        status_code=status.HTTP_204_NO_CONTENT,
        operation_id=f"delete{noun}",
        responses=errors(403, 404, 412),
    )
    def delete_rule(
        space: str, rule_id: str, work: WorkDep, who: PrincipalDep, if_match: IfMatch = None
    ) -> None:
        with work as db:
            rules.delete(db, who, space, tier, rule_id, if_match)

    @router.get("/{rule_id}/history", operation_id=f"get{noun}History", responses=errors(403, 404))
    def rule_history(
        space: str,
        rule_id: str,
        work: WorkDep,
        who: PrincipalDep,
        cursor: Cursor = None,
        limit: Limit = 100,
    ) -> Page[RuleChangeRead]:
        """Who changed what and when, with the rule before and after; kept after deletion."""
        with work as db:
            return rules.history(db, who, space, rule_id, cursor, limit)

    return router


hypotheses = tier_router("hypothesis", "hypotheses", ("testing", "promoted", "refuted"))
principles = tier_router("principle", "principles", ("active", "retired"))
