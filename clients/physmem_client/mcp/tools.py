"""The tools: what a model may do with the memory, each a thin call to the service."""

# No `from __future__ import annotations`: the SDK reads these signatures at runtime to build
# each tool's input schema.

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated, Any, Literal

from mcp.server.mcpserver import MCPServer
from mcp.server.mcpserver.exceptions import ToolError
from mcp.types import ToolAnnotations
from pydantic import BaseModel, Field

from physmem_client.errors import NotFound, PhysMemError
from physmem_client.mcp.spaces import NoSpace, SpaceClients
from physmem_client.models import (
    Action,
    Arm,
    Context,
    EpisodeEnd,
    Experience,
    Outcome,
    RecordResult,
    Rule,
    RuleChange,
    RuleDraft,
    RuleType,
)

PREDICATE = (
    'A condition on the symbolic state: {"key": K, "op": OP, "value": V} with OP one of eq ne in '
    'not_in lt le gt ge contains empty nonempty exists, combined with {"all": [...]}, '
    '{"any": [...]} and {"not": ...}. {} matches every state; a missing key makes a condition '
    "false."
)

SpaceName = Annotated[
    str | None,
    Field(description="The space (one task in one deployment); omit for the server's default"),
]
EpisodeLabel = Annotated[
    str,
    Field(
        min_length=1,
        max_length=100,
        pattern=r"^[A-Za-z0-9._:-]+$",
        description="The episode's label, e.g. '12'",
    ),
]
SymbolicState = Annotated[
    dict[str, Any] | None,
    Field(
        description="The symbolic state the action was taken in (the task card's key "
        'properties), e.g. {"target_blocked_by_colors": ["green"], "progress": 0.5}'
    ),
]


class RuleList(BaseModel):
    space: str
    tier: Literal["principle", "hypothesis"]
    rules: list[Rule]


class Explanation(BaseModel):
    """A rule and how it came to be what it is."""

    rule: Rule
    history: list[RuleChange] = Field(
        description="Oldest first: created, promoted, demoted, edited, with before and after"
    )


@contextmanager
def _answered(spaces: SpaceClients) -> Iterator[None]:
    """The service's refusals become tool errors the model reads, never a crashed call."""
    try:
        yield
    except PhysMemError as error:
        raise ToolError(spaces.explain(error)) from None
    except NoSpace as error:
        raise ToolError(str(error)) from None


def add_tools(server: MCPServer[Any], spaces: SpaceClients) -> None:
    @server.tool(
        description="Report one action you took and what came of it. Call it after every "
        "action, failures included: they teach the memory most. Number the steps of an "
        "episode from 0. When this outcome is the consequence of an earlier step (a too-early "
        "move that only shows now), name that step's client_id in caused_by. When you took the "
        "action because get_context offered it as a probe, set probe_of to the probe's "
        "rule_id. The answer says how well the memory anticipated the outcome (rho, 0 to 1) "
        "and whether it was a surprise.",
        annotations=ToolAnnotations(
            read_only_hint=False, destructive_hint=False, idempotent_hint=True
        ),
    )
    async def record_experience(
        episode: EpisodeLabel,
        step: Annotated[int, Field(ge=0, description="The step within the episode, from 0")],
        action: Annotated[
            Action,
            Field(
                description="What was tried: type (one of the task's action types), args, "
                "and text in words"
            ),
        ],
        outcome: Annotated[
            Outcome,
            Field(
                description="What came of it: success, and optionally reward, fail_tag (a "
                "short failure label) and error_code"
            ),
        ],
        symbolic_state: SymbolicState = None,
        context: Annotated[
            dict[str, Any] | None, Field(description="Task and subtask, e.g. {'subtask': ...}")
        ] = None,
        observation: Annotated[
            dict[str, Any] | None,
            Field(description='What was seen, e.g. {"keyframes": [{"uri": "file:///..."}]}'),
        ] = None,
        applied_principles: Annotated[
            list[str] | None, Field(description="Ids of the principles you followed")
        ] = None,
        applied_hypotheses: Annotated[
            list[str] | None, Field(description="Ids of the hypotheses you followed")
        ] = None,
        caused_by: Annotated[
            list[str] | None,
            Field(
                description="client_ids of earlier experiences of this episode whose action "
                "this outcome is blamed on"
            ),
        ] = None,
        probe_of: Annotated[
            str | None, Field(description="The rule_id of the probe this action took")
        ] = None,
        client_id: Annotated[
            str | None,
            Field(
                description="Your id for this experience; the same id again is not stored "
                "twice. Default: mcp-<episode>-<step>, the id caused_by names it by"
            ),
        ] = None,
        space: SpaceName = None,
    ) -> RecordResult:
        experience = Experience(
            client_id=client_id or f"mcp-{episode}-{step}",
            episode=episode,
            step=step,
            action=action,
            outcome=outcome,
            context=context or {},
            symbolic_state=symbolic_state or {},
            observation=observation or {},
            applied_principles=applied_principles or [],
            applied_hypotheses=applied_hypotheses or [],
            caused_by=caused_by or [],
            probe_of=probe_of,
        )
        with _answered(spaces):
            return await spaces(space).record(experience)

    @server.tool(
        description="Close an episode when its task is done or abandoned. Ending episodes is "
        "what moves the memory on: hypotheses get drafted and tested, confirmed ones become "
        "principles, and principles nobody needs any more fade. Ending an episode again "
        "answers what the first end did.",
        annotations=ToolAnnotations(read_only_hint=False, idempotent_hint=True),
    )
    async def end_episode(
        episode: EpisodeLabel,
        success: Annotated[bool, Field(description="Whether the episode's task succeeded")],
        score: Annotated[float | None, Field(description="An optional task score")] = None,
        space: SpaceName = None,
    ) -> EpisodeEnd:
        with _answered(spaces):
            return await spaces(space).end_episode(episode, success, score)

    @server.tool(
        description="What the memory knows that bears on the decision at hand. Call it before "
        "choosing an action, with the current symbolic state and, if you have one in mind, the "
        "action type. prompt_block is ready to read. principles were verified by earlier "
        "attempts (apply them; confidence is how reliable each has been). hypotheses are not "
        "verified yet (weigh them). probes ask you to take action_type once here although "
        "memory advises against it, to check it still holds; if you do, report that "
        "experience with probe_of set to the probe's rule_id.",
        annotations=ToolAnnotations(read_only_hint=True),
    )
    async def get_context(
        state: SymbolicState = None,
        action_type: Annotated[
            str | None, Field(description="The action type you are considering")
        ] = None,
        q: Annotated[
            str | None, Field(description="Words to rank rules by, e.g. the subtask")
        ] = None,
        k: Annotated[
            int | None, Field(ge=0, le=50, description="Principles to serve at most")
        ] = None,
        space: SpaceName = None,
    ) -> Context:
        with _answered(spaces):
            return await spaces(space).context(action_type, state, q, k)

    @server.tool(
        description="List a space's rules: its principles (long-term memory, verified by "
        "experience) by default, or with tier='hypothesis' its hypotheses (working memory, "
        "under test). Principles are 'active' or 'retired'; hypotheses 'testing', 'promoted' "
        "or 'refuted'.",
        annotations=ToolAnnotations(read_only_hint=True),
    )
    async def list_principles(
        tier: Literal["principle", "hypothesis"] = "principle",
        status: Literal["active", "retired", "testing", "promoted", "refuted"] | None = None,
        action_type: Annotated[
            str | None, Field(description="Only rules about this action type")
        ] = None,
        space: SpaceName = None,
    ) -> RuleList:
        with _answered(spaces):
            client = spaces(space)
            rules = await client.rules(tier, status, action_type)
        return RuleList(space=client.space, tier=tier, rules=rules)

    @server.tool(
        description="Propose a rule you believe holds. It enters working memory as a hypothesis "
        "under test, never long-term memory directly: it is served as unverified until later "
        "experience confirms it, and refuted if experience contradicts it. Give it a machine "
        "part experience can test: actions, when and expect. AVOID expects failure and PREFER "
        "success; SEQUENCE ('do X before Y') is written on Y with a when saying X is still "
        "pending; COMPARE carries two arms; GENERAL has no expect and cannot verify itself. "
        "Needs an operator key.",
        annotations=ToolAnnotations(read_only_hint=False, destructive_hint=False),
    )
    async def propose_principle(
        type: Annotated[RuleType, Field(description="AVOID, PREFER, SEQUENCE, COMPARE or GENERAL")],
        statement: Annotated[
            str,
            Field(min_length=1, max_length=2000, description="The rule in one plain sentence"),
        ],
        actions: Annotated[
            list[str] | None, Field(description="The action types it speaks about; none: all")
        ] = None,
        when: Annotated[dict[str, Any] | None, Field(description=PREDICATE)] = None,
        expect: Annotated[
            Literal["failure", "success"] | None,
            Field(description="What taking the action predicts when `when` holds"),
        ] = None,
        trigger_conditions: Annotated[str, Field(description="When it applies, in words")] = "",
        evidence: Annotated[str, Field(description="What you saw that suggests it")] = "",
        arms: Annotated[
            list[Arm] | None, Field(description="COMPARE only: the two cases it compares")
        ] = None,
        space: SpaceName = None,
    ) -> Rule:
        draft = RuleDraft(
            type=type,
            statement=statement,
            trigger_conditions=trigger_conditions,
            evidence=evidence,
            actions=actions or [],
            when=when or {},
            expect=expect,
            arms=arms or [],
        )
        with _answered(spaces):
            return await spaces(space).add_rule(draft, tier="hypothesis")

    @server.tool(
        description="Why the memory holds a rule: the rule itself (statement, conditions, "
        "evidence, support and contradictions, confidence, status) and its history (how it was "
        "created, promoted, demoted or edited, and when). Works for principles and hypotheses; "
        "rule ids come from get_context, list_principles and propose_principle.",
        annotations=ToolAnnotations(read_only_hint=True),
    )
    async def explain_rule(
        rule_id: Annotated[str, Field(min_length=1, description="The rule's id")],
        space: SpaceName = None,
    ) -> Explanation:
        with _answered(spaces):
            client = spaces(space)
            try:
                rule = await client.rule(rule_id, "principle")
            except NotFound as first:
                try:
                    rule = await client.rule(rule_id, "hypothesis")
                except NotFound as second:
                    said = dict.fromkeys([spaces.explain(first), spaces.explain(second)])
                    raise ToolError("; ".join(said)) from None
            history = await client.history(rule.id, rule.tier)
        return Explanation(rule=rule, history=history)
