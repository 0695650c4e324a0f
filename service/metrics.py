"""The service's Prometheus instruments, on a `prometheus_client` registry of their own (one per
app, so that apps in one process do not share series), and the scrape that shows a key only its
spaces' series."""

from __future__ import annotations

import copy
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from typing import Any

from prometheus_client import CollectorRegistry, Counter, Histogram
from prometheus_client.exposition import generate_latest
from prometheus_client.metrics_core import GaugeMetricFamily, Metric

Labels = tuple[tuple[str, str], ...]
Shown = Callable[[Mapping[str, str]], bool]


def _everything(_: Mapping[str, str]) -> bool:
    return True


def of_spaces(spaces: Collection[str] | None) -> Shown:
    """Which series a key may see: all of them, or (a key scoped to some spaces) only those
    labelled with one of its spaces; process-wide series add up every space, so they go."""
    if spaces is None:
        return _everything
    wanted = frozenset(spaces)
    return lambda labels: labels.get("space") in wanted


LATENCY_BUCKETS = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0)


def gauge(name: str, help_text: str, values: Iterable[tuple[Labels, float]]) -> Metric:
    """A gauge read at scrape time (from the database), not kept in the registry."""
    family = GaugeMetricFamily(name, help_text)
    for labels, value in values:
        family.add_sample(name, dict(labels), value)
    return family


class _Scrape:
    """What one scrape exposes: the shown samples of each family, without the `_created`
    series prometheus_client adds (this service never exposed them)."""

    def __init__(self, families: Iterable[Metric], shown: Shown) -> None:
        self._families = families
        self._shown = shown

    def collect(self) -> Iterable[Metric]:
        for family in self._families:
            kept = copy.copy(family)
            kept.samples = [
                s
                for s in family.samples
                if not s.name.endswith("_created") and self._shown(s.labels)
            ]
            yield kept


class Metrics:
    """The service's own instruments; database-backed gauges are read at scrape time."""

    def __init__(self) -> None:
        self.registry = CollectorRegistry()

        def counter(name: str, help_text: str, *labels: str) -> Counter:
            return Counter(name, help_text, labels, registry=self.registry)

        self.requests = counter(
            "physmem_http_requests_total", "HTTP requests answered", "method", "route", "status"
        )
        self.experiences = counter(
            "physmem_experiences_recorded_total", "Experiences stored", "space"
        )
        self.surprises = counter("physmem_surprises_total", "Experiences with rho < 1", "space")
        self.consolidations = counter(
            "physmem_consolidations_total", "Consolidation cycles", "space", "trigger"
        )
        self.llm_requests = counter(
            "physmem_llm_requests_total", "Reflection model requests", "space"
        )
        self.llm_tokens = counter(
            "physmem_llm_tokens_total", "Reflection model tokens", "kind", "space"
        )
        self.llm_rejected = counter(
            "physmem_llm_drafts_rejected_total",
            "Model drafts or replies rejected, by reason",
            "reason",
            "space",
        )
        self.llm_failures = counter(
            "physmem_llm_failures_total",
            "Reflection requests that gave nothing, by reason",
            "reason",
            "space",
        )
        self.llm_fallbacks = counter(
            "physmem_llm_fallbacks_total",
            "Clusters drafted by induction as the model was down",
            "space",
        )
        self.latency = Histogram(
            "physmem_http_request_duration_seconds",
            "HTTP request latency",
            ["route"],
            buckets=LATENCY_BUCKETS,
            registry=self.registry,
        )

    def consolidated(self, space: str, trigger: str, details: Mapping[str, Any]) -> None:
        """Count one cycle and what its drafter spent (from the cycle report's details)."""
        self.consolidations.labels(space=space, trigger=trigger).inc()
        llm = details.get("llm") or {}
        if llm.get("requests"):
            self.llm_requests.labels(space=space).inc(llm["requests"])
        for kind in ("prompt", "completion"):
            if llm.get(f"{kind}_tokens"):
                self.llm_tokens.labels(space=space, kind=kind).inc(llm[f"{kind}_tokens"])
        for reason, count in (llm.get("rejected") or {}).items():
            self.llm_rejected.labels(space=space, reason=reason).inc(count)
        for reason, count in (llm.get("failed") or {}).items():
            self.llm_failures.labels(space=space, reason=reason).inc(count)
        if llm.get("fallbacks"):
            self.llm_fallbacks.labels(space=space).inc(llm["fallbacks"])

    def render(self, gauges: Sequence[Metric], shown: Shown = _everything) -> str:
        """The text exposition (format 0.0.4) of the instruments, then of ``gauges``, which
        are already only those the key may see."""
        own = generate_latest(_Scrape(self.registry.collect(), shown))
        return (own + generate_latest(_Scrape(gauges, _everything))).decode()
