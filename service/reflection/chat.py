"""The `openai` drafter: a language (or vision-language) model behind a chat-completions API.

It drafts per cluster, reads the reply strictly (see :mod:`service.reflection.parsing`) and
raises :class:`DraftFailed` when a cluster got nothing usable, so the cycle keeps that cluster's
news for the next one. When the endpoint cannot be reached and the space allows it, the cycle
falls back to the `induction` drafter for the rest of its clusters.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from physmem_client.chat import BadReply, Endpoint, EndpointUnavailable, complete

from service.loop.rules import fingerprint, statement_key
from service.reflection.base import Brief, Case, Draft, Drafter, DraftFailed, Usage
from service.reflection.parsing import Rejected, Vocabulary, read_draft, read_reply
from service.reflection.prompting import image_part, messages, samples, user_text
from service.schemas.space import OpenAIReflection

log = logging.getLogger("physmem.reflection")

ImageLoader = Callable[[str], tuple[str, bytes] | None]


class ChatDrafter:
    """One instance per consolidation cycle: it counts that cycle's requests and tokens."""

    name = "openai"

    def __init__(
        self,
        config: OpenAIReflection,
        *,
        space: str,
        api_key: str | None,
        fallback: Drafter | None,
        load_image: ImageLoader | None = None,
    ) -> None:
        self.config = config
        self.space = space
        self.endpoint = Endpoint(
            base_url=str(config.base_url),
            model=config.model,
            api_key=api_key,
            timeout_seconds=config.timeout_seconds,
            max_retries=config.max_retries,
            backoff_seconds=config.backoff_seconds,
            max_concurrency=config.max_concurrency,
        )
        self.fallback = fallback
        self.load_image = load_image
        self.usage = Usage()
        self._down = False
        self._clusters = 0
        self._images_left = config.max_images_per_cycle if config.vision else 0

    def draft(self, brief: Brief) -> list[Draft]:
        if self._down:  # once per cycle is enough to wait for a dead endpoint
            if self.fallback is None:
                raise DraftFailed("endpoint unavailable")
            return self._fall_back(brief)
        if self._clusters >= self.config.max_clusters_per_cycle:
            raise DraftFailed("cluster budget of this cycle spent")
        self._clusters += 1
        vocabulary = Vocabulary.observed(brief.population, brief.task.get("actions", ()))
        picked = samples(brief.cluster, self.config.samples_per_cluster)
        images = self._images(picked)
        started = time.perf_counter()
        try:
            reply = complete(
                self.endpoint,
                messages(user_text(brief, vocabulary, picked), images),
                max_tokens=self.config.max_tokens,
                temperature=self.config.temperature,
                json_mode=self.config.json_mode,
            )
        except EndpointUnavailable as error:
            self.usage.fail("unavailable")
            log.warning("space %s: reflection endpoint unavailable: %s", self.space, error)
            self._down = True
            if self.fallback is not None:
                return self._fall_back(brief)
            raise DraftFailed("endpoint unavailable") from error
        except BadReply as error:
            self.usage.fail("bad_reply")
            log.warning("space %s: reflection reply unusable: %s", self.space, error)
            raise DraftFailed("bad reply") from error
        finally:
            self.usage.seconds += time.perf_counter() - started
        self.usage.requests += 1
        self.usage.images += len(images)
        self.usage.prompt_tokens += reply.prompt_tokens
        self.usage.completion_tokens += reply.completion_tokens
        return self._read(reply.text, reply.finish_reason, vocabulary, brief)

    def _read(self, text: str, finish: str, vocabulary: Vocabulary, brief: Brief) -> list[Draft]:
        try:
            items = read_reply(text, finish)
        except Rejected as rejected:
            self._reject(rejected)
            raise DraftFailed(rejected.reason) from rejected
        drafts: list[Draft] = []
        invalid = 0
        prints = set(brief.existing_fingerprints)
        statements = {statement_key(s) for s in brief.existing_statements}
        for item in items:
            try:
                made = read_draft(item, vocabulary)
            except Rejected as rejected:
                self._reject(rejected)
                invalid += 1
                continue
            printed = fingerprint(made.type, made.actions, made.when, made.expect)
            said = statement_key(made.statement)
            if printed in prints or said in statements:
                self.usage.reject("repeats_known")
                continue
            prints.add(printed)
            statements.add(said)
            drafts.append(replace(made, source=self.name))
        if invalid and not drafts:
            raise DraftFailed("every draft in the reply was rejected")
        return drafts[: brief.limit]

    def _reject(self, rejected: Rejected) -> None:
        self.usage.reject(rejected.reason)
        log.warning("space %s: draft rejected (%s): %s", self.space, rejected.reason, rejected)

    def _images(self, picked: list[Case]) -> list[dict[str, Any]]:
        parts: list[dict[str, Any]] = []
        if self.load_image is None:
            return parts
        for case in picked:
            for ref in case.keyframes:
                if self._images_left <= 0:
                    return parts
                loaded = self.load_image(ref)
                if loaded is not None:
                    parts.append(image_part(*loaded))
                    self._images_left -= 1
        return parts

    def _fall_back(self, brief: Brief) -> list[Draft]:
        assert self.fallback is not None
        self.usage.fallbacks += 1
        return [replace(d, source=self.fallback.name) for d in self.fallback.draft(brief)]
