"""Small helpers for messages people read."""

from __future__ import annotations


def article(word: str) -> str:
    """``word`` with its indefinite article: "an operator", "a robot", "an AVOID"."""
    return f"an {word}" if word[:1].lower() in "aeiou" else f"a {word}"
