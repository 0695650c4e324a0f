"""A small Prometheus text-format registry: counters and histograms, thread-safe."""

from __future__ import annotations

import threading
from collections import defaultdict
from collections.abc import Callable, Collection, Iterable, Mapping
from typing import Any

Labels = tuple[tuple[str, str], ...]
Shown = Callable[[Labels], bool]


def _everything(_: Labels) -> bool:
    return True


def of_spaces(spaces: Collection[str] | None) -> Shown:
    """Which series a key may see: all of them, or (a key scoped to some spaces) only those
    labelled with one of its spaces; process-wide series add up every space, so they go."""
    if spaces is None:
        return _everything
    wanted = frozenset(spaces)
    return lambda labels: any(k == "space" and v in wanted for k, v in labels)


LATENCY_BUCKETS = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0)


def _escape(value: str) -> str:
    return value.replace("\\", "\\\\").replace("\n", "\\n").replace('"', '\\"')


def _labels(labels: Labels, extra: Iterable[tuple[str, str]] = ()) -> str:
    pairs = [*labels, *extra]
    if not pairs:
        return ""
    return "{" + ",".join(f'{k}="{_escape(v)}"' for k, v in pairs) + "}"


class Counter:
    def __init__(self, name: str, help_text: str) -> None:
        self.name, self.help = name, help_text
        self._values: dict[Labels, float] = defaultdict(float)
        self._lock = threading.Lock()

    def inc(self, amount: float = 1.0, **labels: str) -> None:
        key = tuple(sorted(labels.items()))
        with self._lock:
            self._values[key] += amount

    def value(self, **labels: str) -> float:
        return self._values.get(tuple(sorted(labels.items())), 0.0)

    def render(self, shown: Shown = _everything) -> list[str]:
        lines = [f"# HELP {self.name} {self.help}", f"# TYPE {self.name} counter"]
        with self._lock:
            items = sorted(self._values.items())
        lines += [f"{self.name}{_labels(k)} {v:g}" for k, v in items if shown(k)]
        return lines


class Histogram:
    def __init__(self, name: str, help_text: str, buckets: tuple[float, ...]) -> None:
        self.name, self.help, self.buckets = name, help_text, buckets
        self._counts: dict[Labels, list[int]] = {}
        self._sums: dict[Labels, float] = defaultdict(float)
        self._lock = threading.Lock()

    def observe(self, value: float, **labels: str) -> None:
        key = tuple(sorted(labels.items()))
        with self._lock:
            counts = self._counts.setdefault(key, [0] * (len(self.buckets) + 1))
            for index, bound in enumerate(self.buckets):
                if value <= bound:
                    counts[index] += 1
            counts[-1] += 1
            self._sums[key] += value

    def render(self, shown: Shown = _everything) -> list[str]:
        lines = [f"# HELP {self.name} {self.help}", f"# TYPE {self.name} histogram"]
        with self._lock:
            items = sorted((k, list(v)) for k, v in self._counts.items() if shown(k))
            sums = dict(self._sums)
        for key, counts in items:
            for bound, count in zip(self.buckets, counts, strict=False):
                lines.append(f"{self.name}_bucket{_labels(key, [('le', f'{bound:g}')])} {count}")
            lines.append(f"{self.name}_bucket{_labels(key, [('le', '+Inf')])} {counts[-1]}")
            lines.append(f"{self.name}_sum{_labels(key)} {sums[key]:.6f}")
            lines.append(f"{self.name}_count{_labels(key)} {counts[-1]}")
        return lines


def gauge(name: str, help_text: str, values: Iterable[tuple[Labels, float]]) -> list[str]:
    lines = [f"# HELP {name} {help_text}", f"# TYPE {name} gauge"]
    lines += [f"{name}{_labels(k)} {v:g}" for k, v in values]
    return lines


class Metrics:
    """The service's own instruments; database-backed gauges are read at scrape time."""

    def __init__(self) -> None:
        self.requests = Counter("physmem_http_requests_total", "HTTP requests answered")
        self.latency = Histogram(
            "physmem_http_request_duration_seconds", "HTTP request latency", LATENCY_BUCKETS
        )
        self.experiences = Counter("physmem_experiences_recorded_total", "Experiences stored")
        self.surprises = Counter("physmem_surprises_total", "Experiences with rho < 1")
        self.consolidations = Counter("physmem_consolidations_total", "Consolidation cycles")
        self.llm_requests = Counter("physmem_llm_requests_total", "Reflection model requests")
        self.llm_tokens = Counter("physmem_llm_tokens_total", "Reflection model tokens")
        self.llm_rejected = Counter(
            "physmem_llm_drafts_rejected_total", "Model drafts or replies rejected, by reason"
        )
        self.llm_failures = Counter(
            "physmem_llm_failures_total", "Reflection requests that gave nothing, by reason"
        )
        self.llm_fallbacks = Counter(
            "physmem_llm_fallbacks_total", "Clusters drafted by induction as the model was down"
        )

    def consolidated(self, space: str, trigger: str, details: Mapping[str, Any]) -> None:
        """Count one cycle and what its drafter spent (from the cycle report's details)."""
        self.consolidations.inc(space=space, trigger=trigger)
        llm = details.get("llm") or {}
        if llm.get("requests"):
            self.llm_requests.inc(llm["requests"], space=space)
        for kind in ("prompt", "completion"):
            if llm.get(f"{kind}_tokens"):
                self.llm_tokens.inc(llm[f"{kind}_tokens"], space=space, kind=kind)
        for reason, count in (llm.get("rejected") or {}).items():
            self.llm_rejected.inc(count, space=space, reason=reason)
        for reason, count in (llm.get("failed") or {}).items():
            self.llm_failures.inc(count, space=space, reason=reason)
        if llm.get("fallbacks"):
            self.llm_fallbacks.inc(llm["fallbacks"], space=space)

    def render(self, gauges: list[str], shown: Shown = _everything) -> str:
        lines: list[str] = []
        for instrument in (
            self.requests,
            self.experiences,
            self.surprises,
            self.consolidations,
            self.llm_requests,
            self.llm_tokens,
            self.llm_rejected,
            self.llm_failures,
            self.llm_fallbacks,
        ):
            lines += instrument.render(shown)
        lines += self.latency.render(shown)
        lines += gauges
        return "\n".join(lines) + "\n"
