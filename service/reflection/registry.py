"""Drafters by name: a fresh one per consolidation cycle."""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping

from service.reflection import endpoints
from service.reflection.base import Brief, Draft, Drafter, DraftFailed, Usage
from service.reflection.chat import ChatDrafter, ImageLoader
from service.reflection.induction import InductionDrafter
from service.schemas.space import SpaceConfig

log = logging.getLogger("physmem.reflection")


class RefusedDrafter:
    """Stands in for a model endpoint the service does not allow: every cluster fails, so
    its news waits until an administrator allows the endpoint or the space changes it."""

    name = "openai"

    def __init__(self, reason: str) -> None:
        self.reason = reason
        self.usage = Usage()

    def draft(self, brief: Brief) -> list[Draft]:
        self.usage.fail("endpoint_not_allowed")
        raise DraftFailed(self.reason)


def drafter_for(
    config: SpaceConfig,
    space: str,
    load_image: ImageLoader | None = None,
    environ: Mapping[str, str] = os.environ,
    policy: endpoints.EndpointPolicy | None = None,
) -> Drafter:
    """The drafter the space's config asks for, within what the service allows."""
    if config.reflection != "openai" or config.openai is None:
        return InductionDrafter()
    settings = config.openai
    policy = policy or endpoints.installed()
    fallback = InductionDrafter() if settings.fallback == "induction" else None
    problem = policy.url_problem(str(settings.base_url))
    if problem is not None:
        log.warning("space %s: reflection endpoint refused: %s", space, problem)
        return fallback if fallback is not None else RefusedDrafter(problem)
    key = None
    if settings.api_key_env:
        refused = policy.key_problem(settings.api_key_env)
        if refused is None:
            key = environ.get(settings.api_key_env)
        else:
            # The request goes out without a key rather than with a secret it must not carry.
            log.warning("space %s: api_key_env refused: %s", space, refused)
    return ChatDrafter(settings, space=space, api_key=key, fallback=fallback, load_image=load_image)
