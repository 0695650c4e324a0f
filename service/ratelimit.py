"""Token buckets: each key (an API key, or a client address for failed authentications) may
spend ``rate`` tokens a second, in bursts of ``burst``.

Buckets live in the process, so with several replicas a key's allowance is per replica.

Written here rather than taken from `limits` (and `slowapi` on top of it) or `pyrate-limiter`:
what the callers need is one call that spends a token or says how many seconds until the next
one (the Retry-After the 429 carries), with a fractional rate, a burst, a cost per take and a
bound on how many keys are remembered. `limits` counts requests in fixed or moving windows, so
its answer to "when may I retry" is the window's reset, not the next token; slowapi adds
per-route decorators where the limit here is per key and per failing address in one dependency;
pyrate-limiter's buckets raise or block instead of answering with the wait. Each would be a
dependency wrapped in as much code as the bucket itself, which is twenty lines.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass


@dataclass
class _Bucket:
    tokens: float
    stamp: float


class RateLimiter:
    def __init__(self, rate: float, burst: int, max_keys: int = 100_000) -> None:
        self.rate = rate
        self.burst = max(1, burst)
        self._buckets: dict[str, _Bucket] = {}
        self._lock = threading.Lock()
        self._max_keys = max_keys

    def take(self, key: str, now: float | None = None) -> float:
        """0.0 when the request may go ahead (it spends a token), else the seconds until it
        may."""
        return self._spend(key, 1.0, now)

    def wait(self, key: str, now: float | None = None) -> float:
        """What ``take`` would answer, without spending anything."""
        return self._spend(key, 0.0, now)

    def _spend(self, key: str, cost: float, now: float | None) -> float:
        if self.rate <= 0:
            return 0.0
        now = time.monotonic() if now is None else now
        with self._lock:
            bucket = self._buckets.get(key)
            if bucket is None:
                if len(self._buckets) >= self._max_keys:
                    self._buckets.clear()
                bucket = self._buckets[key] = _Bucket(float(self.burst), now)
            bucket.tokens = min(self.burst, bucket.tokens + (now - bucket.stamp) * self.rate)
            bucket.stamp = now
            if bucket.tokens >= 1.0:
                bucket.tokens -= cost
                return 0.0
            return (1.0 - bucket.tokens) / self.rate


def retry_after_header(seconds: float) -> str:
    return str(max(1, math.ceil(seconds)))
