"""`with client.episode("12") as ep:` numbers steps and always ends the episode."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import TracebackType
from typing import Any, Protocol

from physmem_client.models import Action, Experience, Outcome


class Sink(Protocol):
    """Where experiences go: a MemoryClient (now) or an Outbox (durably, later)."""

    def record(self, experience: Experience) -> Any: ...

    def end_episode(self, episode: str, success: bool, score: float | None = None) -> Any: ...


class Episode:
    def __init__(self, sink: Sink, episode: str, robot: str = "robot") -> None:
        self.sink = sink
        self.episode = episode
        self.robot = robot
        self.step = 0
        self.success: bool | None = None
        self.score: float | None = None
        self.last_actions: list[str] = []

    def __enter__(self) -> Episode:
        return self

    def record(
        self,
        action: str | Action,
        success: bool,
        *,
        symbolic_state: Mapping[str, Any] | None = None,
        fail_tag: str | None = None,
        reward: float | None = None,
        context: Mapping[str, Any] | None = None,
        applied_principles: Sequence[str] = (),
        applied_hypotheses: Sequence[str] = (),
    ) -> Any:
        """Record the next step; its client_id is robot-episode-step, so a retry is a no-op."""
        act = action if isinstance(action, Action) else Action(type=action, text=action)
        experience = Experience(
            client_id=f"{self.robot}-{self.episode}-{self.step}",
            episode=self.episode,
            step=self.step,
            action=act,
            outcome=Outcome(success=success, fail_tag=fail_tag, reward=reward),
            context=dict(context or {}),
            symbolic_state=dict(symbolic_state or {}),
            applied_principles=list(applied_principles),
            applied_hypotheses=list(applied_hypotheses),
        )
        self.step += 1
        self.last_actions.append(act.text or act.type)
        return self.sink.record(experience)

    def finish(self, success: bool, score: float | None = None) -> None:
        self.success, self.score = success, score

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        success = bool(self.success) if kind is None else False
        self.sink.end_episode(self.episode, success, self.score)
