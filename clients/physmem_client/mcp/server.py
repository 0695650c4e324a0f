"""The MCP server: the tools, each space's principles and task card as resources, and the
planner prompt; all of it over HTTP to a running service, never its database."""

# No `from __future__ import annotations`: the SDK reads the resource and prompt signatures
# at runtime.

import json
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated, Any

from mcp.server.mcpserver import MCPServer
from mcp.server.mcpserver.exceptions import ResourceError, ResourceNotFoundError
from mcp.shared.exceptions import MCPError
from mcp.types import INTERNAL_ERROR, INVALID_PARAMS
from mcp.types import Resource as ListedResource
from pydantic import Field

from physmem_client.errors import NotFound, PhysMemError, Unavailable
from physmem_client.mcp.spaces import NoSpace, SpaceClients
from physmem_client.mcp.tools import RuleList, add_tools
from physmem_client.prompt import compose

INSTRUCTIONS = """\
PhysMem is a memory that learns physical rules from a robot's attempts. Before each decision,
call get_context with the current symbolic state: apply its principles, weigh its hypotheses,
and take a probe when one is offered. After each action, report it with record_experience
(probe_of when it was a probe; caused_by when its outcome is an earlier step's doing). End each
episode with end_episode. propose_principle adds a hypothesis that later experience tests;
explain_rule shows why a rule is held."""

PRINCIPLES = "physmem://spaces/{space}/principles"
TASK = "physmem://spaces/{space}/task"


class PhysMemServer(MCPServer[Any]):
    """Lists each space the key can see as two resources, read through the templates."""

    def __init__(self, spaces: SpaceClients) -> None:
        super().__init__("physmem", instructions=INSTRUCTIONS, log_level="WARNING")
        self.spaces = spaces

    async def list_resources(self) -> list[ListedResource]:
        listed = await super().list_resources()
        for name in await self.spaces.names():
            listed += [
                ListedResource(
                    uri=PRINCIPLES.format(space=name),
                    name=f"{name}-principles",
                    title=f"Principles of {name}",
                    description="Long-term memory: the rules experience has verified",
                    mime_type="application/json",
                ),
                ListedResource(
                    uri=TASK.format(space=name),
                    name=f"{name}-task",
                    title=f"Task card of {name}",
                    description="The task: name, description, action types, key properties",
                    mime_type="application/json",
                ),
            ]
        return listed


@contextmanager
def _readable(spaces: SpaceClients) -> Iterator[None]:
    try:
        yield
    except NotFound as error:
        raise ResourceNotFoundError(spaces.explain(error)) from None
    except PhysMemError as error:
        raise ResourceError(spaces.explain(error)) from None


@contextmanager
def _prompt_errors(spaces: SpaceClients) -> Iterator[None]:
    try:
        yield
    except NoSpace as error:
        raise MCPError(INVALID_PARAMS, str(error)) from None
    except Unavailable as error:
        raise MCPError(INTERNAL_ERROR, spaces.explain(error)) from None
    except PhysMemError as error:
        raise MCPError(INVALID_PARAMS, spaces.explain(error)) from None


def _state(text: str) -> tuple[str | dict[str, Any], dict[str, Any] | None]:
    """A JSON object is a symbolic state the context can match; anything else is prose."""
    try:
        value = json.loads(text)
    except ValueError:
        return text, None
    return (value, value) if isinstance(value, dict) else (text, None)


def _split(text: str, separator: str) -> list[str]:
    return [part.strip() for part in text.split(separator) if part.strip()]


def build_server(spaces: SpaceClients) -> PhysMemServer:
    server = PhysMemServer(spaces)
    add_tools(server, spaces)

    @server.resource(
        PRINCIPLES,
        name="principles",
        title="A space's principles",
        description="Long-term memory: the active principles, verified by experience",
        mime_type="application/json",
    )
    async def principles(space: str) -> str:
        with _readable(spaces):
            rules = await spaces(space).rules("principle", status="active")
        return RuleList(space=space, tier="principle", rules=rules).model_dump_json(indent=2)

    @server.resource(
        TASK,
        name="task",
        title="A space's task card",
        description="The task: name, description, action types and key properties",
        mime_type="application/json",
    )
    async def task(space: str) -> str:
        with _readable(spaces):
            found = await spaces(space).get_space()
        return json.dumps(found.task, indent=2)

    @server.prompt(
        name="planner_prompt",
        title="Planner prompt",
        description="The planner's prompt in eight sections (task, actions, strategic guidance, "
        "current state, repeated-action warning, long-term memory, working memory, action "
        "request), from the space's task card and the memory that applies to the state.",
    )
    async def planner_prompt(
        state: Annotated[
            str,
            Field(description="The current symbolic state as a JSON object, or in words"),
        ],
        action_type: Annotated[
            str, Field(description="The action type being considered, if any")
        ] = "",
        guidance: Annotated[str, Field(description="Strategic guidance, one line each")] = "",
        last_actions: Annotated[
            str, Field(description="The latest actions taken, comma-separated, oldest first")
        ] = "",
        space: Annotated[str, Field(description="The space; omit for the default")] = "",
    ) -> str:
        shown, matched = _state(state)
        with _prompt_errors(spaces):
            client = spaces(space or None)
            card = (await client.get_space()).task
            context = await client.context(action_type or None, matched)
        name = str(card.get("name") or client.space)
        description = str(card.get("description") or "")
        prompt = compose(
            task=f"{name}: {description}" if description else name,
            actions=[str(a) for a in card.get("actions", [])],
            state=shown,
            context=context,
            guidance=_split(guidance, "\n"),
            last_actions=_split(last_actions, ","),
        )
        return prompt.text

    return server
