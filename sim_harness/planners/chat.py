"""`openai`: a language or vision-language model behind a chat-completions API as the planner.

It gets the clients' eight-section prompt: the task, the actions, the scene in words, the
repeated-action warning and memory (PhysMem's principles and hypotheses in their sections; any
other memory as guidance lines). The reply must name one of the candidate actions, bare, in
quotes or as {"action": "..."}; anything else gets one correction and is then sent as it is,
which the environment answers as an invalid action.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from typing import Any

from physmem_client.chat import Endpoint, complete
from physmem_client.prompt import compose

from sim_harness.bricks.env import ACTION_MENU, PLANNER_TASK
from sim_harness.memory import Candidate, Memory


def _normal(text: str) -> str:
    return re.sub(r"\s+", " ", text.strip().strip("\"'`.").lower())


def read_action(reply: str, allowed: Sequence[str]) -> str | None:
    """The candidate the reply names, or None."""
    text = reply.strip()
    try:
        parsed = json.loads(text)
        if isinstance(parsed, dict) and isinstance(parsed.get("action"), str):
            text = parsed["action"]
    except ValueError:
        pass
    wanted = _normal(text)
    for action in allowed:
        if _normal(action) == wanted:
            return action
    return None


class ChatPlanner:
    name = "openai"

    def __init__(
        self,
        base_url: str,
        model: str,
        api_key: str | None = None,
        timeout_seconds: float = 60.0,
        max_tokens: int = 32,
        task: str = PLANNER_TASK,
        actions: Mapping[str, str] = ACTION_MENU,
    ) -> None:
        self.endpoint = Endpoint(base_url, model, api_key, timeout_seconds, max_retries=2)
        self.max_tokens = max_tokens
        self.task = task  # what the model is told of the task and its actions
        self.actions = dict(actions)
        self.prompt_tokens = 0
        self.completion_tokens = 0
        self.invalid = 0

    def prompt(
        self,
        observation: str,
        candidates: Sequence[Candidate],
        memory: Memory,
        history: Sequence[tuple[str, bool]],
    ) -> str:
        context = memory.decision_context(candidates)
        guidance = [] if context is not None else memory.prompt_text(candidates).splitlines()
        return compose(
            task=self.task,
            actions=self.actions,
            state=observation,
            context=context,
            guidance=[g for g in guidance if g.strip()],
            last_actions=[a for a, _ in history],
            last_outcomes=[ok for _, ok in history],
        ).text

    def choose(
        self,
        observation: str,
        candidates: Sequence[Candidate],
        memory: Memory,
        history: Sequence[tuple[str, bool]],
    ) -> str:
        allowed = [text for text, _, _ in candidates]
        messages: list[dict[str, Any]] = [
            {"role": "user", "content": self.prompt(observation, candidates, memory, history)}
        ]
        reply = ""
        for _ in range(2):
            answer = complete(
                self.endpoint,
                messages,
                max_tokens=self.max_tokens,
                temperature=0.0,
                json_mode=False,
            )
            self.prompt_tokens += answer.prompt_tokens
            self.completion_tokens += answer.completion_tokens
            reply = answer.text
            chosen = read_action(reply, allowed)
            if chosen is not None:
                return chosen
            messages += [
                {"role": "assistant", "content": reply},
                {"role": "user", "content": "Answer with exactly one of: " + "; ".join(allowed)},
            ]
        self.invalid += 1
        return reply.strip()[:64] or "done"
