"""Drafters by name: a fresh one per consolidation cycle."""

from __future__ import annotations

import os
from collections.abc import Mapping

from service.reflection.base import Drafter
from service.reflection.chat import ChatDrafter, ImageLoader
from service.reflection.induction import InductionDrafter
from service.schemas.space import SpaceConfig


def drafter_for(
    config: SpaceConfig,
    space: str,
    load_image: ImageLoader | None = None,
    environ: Mapping[str, str] = os.environ,
) -> Drafter:
    """The drafter the space's config asks for."""
    if config.reflection == "openai" and config.openai is not None:
        settings = config.openai
        key = environ.get(settings.api_key_env) if settings.api_key_env else None
        fallback = InductionDrafter() if settings.fallback == "induction" else None
        return ChatDrafter(
            settings, space=space, api_key=key, fallback=fallback, load_image=load_image
        )
    return InductionDrafter()
