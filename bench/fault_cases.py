"""The bad-input cases of the reliability matrix: one request each, with the answers allowed.

Values that Python's json module would not write (NaN, NUL escapes, lone surrogates, numbers
past the float range) go in as raw JSON text, which is what a hostile or broken client sends.
"""

from __future__ import annotations

import base64
import io
import json
import random
import struct
import zlib
from dataclasses import dataclass, field
from typing import Any

from PIL import Image

OK = frozenset({200, 201, 204})
BAD = frozenset({422})


@dataclass(frozen=True)
class Case:
    group: str
    name: str
    method: str
    path: str
    expect: frozenset[int]
    json: Any = None
    content: bytes | None = None
    params: dict[str, Any] = field(default_factory=dict)
    headers: dict[str, str] = field(default_factory=dict)
    key: str = "admin"  # admin, robot (scoped to lab), planner, none, or a literal header


def step(**extra: Any) -> dict[str, Any]:
    return {
        "episode": "1",
        "action": {"type": "insert"},
        "outcome": {"success": False},
        "symbolic_state": {"slot": 1},
        **extra,
    }


def _raw(text: str) -> bytes:
    return text.encode("utf-8", "surrogatepass")


def _nest(levels: int, leaf: str = "1") -> str:
    return "[" * levels + leaf + "]" * levels


def _png(size: tuple[int, int] = (8, 8), kind: str = "PNG") -> bytes:
    buffer = io.BytesIO()
    Image.new("RGB", size, (10, 20, 30)).save(buffer, kind)
    return buffer.getvalue()


def _bomb() -> bytes:
    """A PNG whose header claims 100,000 x 100,000 pixels."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", 100_000, 100_000, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IEND", b"")


def _frame(data: bytes, **extra: Any) -> dict[str, Any]:
    return {"observation": {"keyframes": [{"data": base64.b64encode(data).decode(), **extra}]}}


def _experience_text(replace: str, value: str) -> bytes:
    """An experience whose ``replace`` placeholder holds the raw JSON ``value``."""
    return _raw(json.dumps(step(symbolic_state={"slot": "@@"})).replace('"@@"', value))


def fixed_cases() -> list[Case]:
    exp = "/v1/spaces/lab/experiences"
    rules = "/v1/spaces/lab/principles"
    cases = [
        # The shape of a body
        Case("body", "malformed JSON", "POST", exp, BAD, content=b'{"episode": '),
        Case("body", "not UTF-8", "POST", exp, BAD, content=b"\xff\xfe{\x00}"),
        Case("body", "empty", "POST", exp, BAD, content=b""),
        Case("body", "a list, not an object", "POST", exp, BAD, json=[step()]),
        Case(
            "body",
            "text/plain",
            "POST",
            exp,
            BAD,
            content=b"{}",
            headers={"content-type": "text/plain"},
        ),
        Case(
            "body", "over the size limit", "POST", exp, frozenset({413}), content=b" " * (1 << 21)
        ),
        Case("body", "unknown field", "POST", exp, BAD, json=step(colour="red")),
        Case("body", "step of the wrong type", "POST", exp, BAD, json=step(step="three")),
        Case("body", "step past 64 bits", "POST", exp, BAD, json=step(step=2**70)),
        Case("body", "a batch of 1001", "POST", exp, BAD, json={"experiences": [step()] * 1001}),
        Case("body", "an empty batch", "POST", exp, BAD, json={"experiences": []}),
        Case("body", "null outcome", "POST", exp, BAD, json=step(outcome=None)),
        # Nesting
        Case("nesting", "body 2,000 levels", "POST", exp, BAD, content=_raw(_nest(2000))),
        Case("nesting", "body 200,000 levels", "POST", exp, BAD, content=_raw(_nest(200_000))),
        Case(
            "nesting", "state 5 levels", "POST", exp, BAD, content=_experience_text("@@", _nest(4))
        ),
        Case(
            "nesting",
            "context 900 levels",
            "POST",
            exp,
            BAD,
            json=step(context={"a": json.loads(_nest(900))}),
        ),
        Case(
            "nesting",
            "predicate 17 levels",
            "POST",
            rules,
            BAD,
            json={
                "type": "AVOID",
                "statement": "deep",
                "when": json.loads('{"not":' * 17 + "{}" + "}" * 17),
            },
        ),
        Case(
            "nesting",
            "predicate 900 levels",
            "POST",
            rules,
            BAD,
            content=_raw(
                '{"type":"AVOID","statement":"d","when":' + '{"not":' * 900 + "{}" + "}" * 900 + "}"
            ),
        ),
        Case(
            "nesting",
            "imported history 900 levels",
            "POST",
            "/v1/spaces/lab/import",
            BAD,
            content=_raw(
                '{"history":[{"rule_id":"r","change":"x","at":"2026-01-01T00:00:00Z","before":{"a":'
                + _nest(900)
                + "}}]}"
            ),
        ),
        Case(
            "nesting",
            "state query 1,990 levels",
            "GET",
            "/v1/spaces/lab/context",
            BAD,
            params={"state": '{"a":' + _nest(1990)[:3990] + "}"},
        ),
        Case(
            "nesting",
            "cursor 1,500 levels",
            "GET",
            "/v1/spaces",
            BAD,
            params={"cursor": base64.urlsafe_b64encode(_nest(1500).encode()).decode()},
        ),
        # Numbers and text no backend stores
        Case("text", "NaN in a state", "POST", exp, BAD, content=_experience_text("@@", "NaN")),
        Case(
            "text",
            "Infinity in a state",
            "POST",
            exp,
            BAD,
            content=_experience_text("@@", "-Infinity"),
        ),
        Case("text", "1e400 in a state", "POST", exp, BAD, content=_experience_text("@@", "1e400")),
        Case(
            "text",
            "NaN reward",
            "POST",
            exp,
            BAD,
            content=_raw(
                json.dumps(step(outcome={"success": True, "reward": "@@"})).replace('"@@"', "NaN")
            ),
        ),
        Case(
            "text",
            "NUL in a state",
            "POST",
            exp,
            BAD,
            content=_experience_text("@@", '"a\\u0000b"'),
        ),
        Case(
            "text",
            "NUL in a key",
            "POST",
            exp,
            BAD,
            content=_raw(json.dumps(step(context={"k@@": 1})).replace("@@", "\\u0000")),
        ),
        Case(
            "text",
            "NUL in an action type",
            "POST",
            exp,
            BAD,
            content=_raw(json.dumps(step(action={"type": "@@"})).replace('"@@"', '"x\\u0000"')),
        ),
        Case(
            "text", "lone surrogate", "POST", exp, BAD, content=_experience_text("@@", '"\\ud800"')
        ),
        Case(
            "text",
            "NUL in a rule statement",
            "POST",
            rules,
            BAD,
            content=_raw('{"type":"AVOID","statement":"a\\u0000"}'),
        ),
        Case(
            "text",
            "NaN in a predicate",
            "POST",
            rules,
            BAD,
            content=_raw(
                '{"type":"AVOID","statement":"n","when":{"key":"a","op":"in","value":[NaN]}}'
            ),
        ),
        Case(
            "text",
            "NUL in the state query",
            "GET",
            "/v1/spaces/lab/context",
            BAD,
            params={"state": '{"a": "\\u0000"}'},
        ),
        Case(
            "text",
            "an emoji (a surrogate pair) is fine",
            "POST",
            exp,
            OK,
            content=_experience_text("@@", '"\\ud83d\\ude00"'),
        ),
        Case(
            "text",
            "a 30-digit integer is fine",
            "POST",
            exp,
            OK,
            content=_experience_text("@@", "9" * 30),
        ),
        Case(
            "text",
            "a 5,000-digit integer",
            "POST",
            exp,
            BAD,
            content=_experience_text("@@", "9" * 5000),
        ),
        Case(
            "text",
            "a 100,000-character statement",
            "POST",
            rules,
            BAD,
            json={"type": "AVOID", "statement": "x" * 100_000},
        ),
        Case(
            "text",
            "300 keys in a state",
            "POST",
            exp,
            BAD,
            json=step(symbolic_state={f"k{i}": i for i in range(300)}),
        ),
        # URLs and queries
        Case("url", "%00 in a space name", "GET", "/v1/spaces/lab%00", BAD),
        Case("url", "%00 in a filter", "GET", exp, BAD, params={"action_type": "insert\x00"}),
        Case("url", "k = -1", "GET", "/v1/spaces/lab/context", BAD, params={"k": -1}),
        Case("url", "k = 10^9", "GET", "/v1/spaces/lab/context", BAD, params={"k": 10**9}),
        Case("url", "limit = 0", "GET", exp, BAD, params={"limit": 0}),
        Case("url", "limit = 10^6", "GET", exp, BAD, params={"limit": 10**6}),
        Case("url", "a cursor we never issued", "GET", exp, BAD, params={"cursor": "!!!"}),
        Case(
            "url",
            "state that is not JSON",
            "GET",
            "/v1/spaces/lab/context",
            BAD,
            params={"state": "{nope"},
        ),
        Case(
            "url",
            "state that is a list",
            "GET",
            "/v1/spaces/lab/context",
            BAD,
            params={"state": "[1]"},
        ),
        Case(
            "url",
            "a 10,000-character space name",
            "GET",
            "/v1/spaces/" + "a" * 10_000,
            frozenset({404, 422}),
        ),
        Case("url", "a non-ASCII space name", "GET", "/v1/spaces/%C3%BCn%C3%AF", frozenset({404})),
        Case(
            "url",
            "keyframe path traversal",
            "GET",
            "/v1/spaces/lab/keyframes/..%2F..%2Fphysmem.db",
            frozenset({404, 422}),
        ),
        Case(
            "url",
            "an episode label with a space",
            "POST",
            "/v1/spaces/lab/episodes/a%20b/end",
            BAD,
            json={"success": True},
        ),
        # Keys
        Case("auth", "no key", "GET", "/v1/spaces", frozenset({401}), key="none"),
        Case("auth", "Basic, not Bearer", "GET", "/v1/spaces", frozenset({401}), key="Basic YTpi"),
        Case("auth", "Bearer without a key", "GET", "/v1/spaces", frozenset({401}), key="Bearer"),
        Case(
            "auth", "an 8 KB key", "GET", "/v1/spaces", frozenset({401}), key="Bearer " + "k" * 8192
        ),
        Case(
            "auth",
            "a robot writing a principle",
            "POST",
            rules,
            frozenset({403}),
            json={"type": "AVOID", "statement": "r"},
            key="robot",
        ),
        Case(
            "auth",
            "a lab robot in another space",
            "POST",
            "/v1/spaces/other/experiences",
            frozenset({403}),
            json=step(),
            key="robot",
        ),
        Case(
            "auth", "a planner reading metrics", "GET", "/metrics", frozenset({403}), key="planner"
        ),
        # Images
        Case("image", "GIF", "POST", exp, BAD, json=step(**_frame(_png(kind="GIF")))),
        Case("image", "BMP", "POST", exp, BAD, json=step(**_frame(_png(kind="BMP")))),
        Case("image", "truncated PNG", "POST", exp, BAD, json=step(**_frame(_png()[:40]))),
        Case("image", "decompression bomb", "POST", exp, BAD, json=step(**_frame(_bomb()))),
        Case(
            "image",
            "not base64",
            "POST",
            exp,
            BAD,
            json=step(observation={"keyframes": [{"data": "@@@"}]}),
        ),
        Case(
            "image",
            "says JPEG, is PNG",
            "POST",
            exp,
            BAD,
            json=step(**_frame(_png(), media_type="image/jpeg")),
        ),
        Case(
            "image",
            "nine keyframes",
            "POST",
            exp,
            BAD,
            json=step(observation={"keyframes": [{"uri": "https://x.example/a.png"}] * 9}),
        ),
        Case(
            "image",
            "a javascript: URI",
            "POST",
            exp,
            BAD,
            json=step(observation={"keyframes": [{"uri": "javascript:alert(1)"}]}),
        ),
        # Rules and ETags
        Case(
            "rules",
            "If-Match that is not an ETag",
            "PATCH",
            rules + "/{rule}",
            frozenset({412}),
            json={"confidence": 0.5},
            headers={"If-Match": "garbage"},
        ),
        Case(
            "rules",
            "If-Match of an old version",
            "PATCH",
            rules + "/{rule}",
            frozenset({412}),
            json={"confidence": 0.5},
            headers={"If-Match": '"{rule}.0.0"'},
        ),
        Case("rules", "a null field", "PATCH", rules + "/{rule}", BAD, json={"statement": None}),
        Case(
            "rules",
            "COMPARE without arms",
            "POST",
            rules,
            BAD,
            json={"type": "COMPARE", "statement": "c"},
        ),
        Case(
            "rules",
            "an unknown operator",
            "POST",
            rules,
            BAD,
            json={
                "type": "AVOID",
                "statement": "o",
                "when": {"key": "a", "op": "like", "value": 1},
            },
        ),
        Case(
            "rules",
            "the same rule twice",
            "POST",
            rules,
            frozenset({409}),
            json={"type": "AVOID", "statement": "again", "actions": ["pick"]},
        ),
        Case(
            "rules",
            "5,001 rules in one import",
            "POST",
            "/v1/spaces/lab/import",
            frozenset({413, 422}),
            json={"hypotheses": [{"type": "GENERAL", "statement": f"r{n}"} for n in range(5001)]},
        ),
        # Space config
        Case("config", "n_max 5", "PATCH", "/v1/spaces/lab", BAD, json={"config": {"n_max": 5}}),
        Case(
            "config",
            "openai without its block",
            "PATCH",
            "/v1/spaces/lab",
            BAD,
            json={"config": {"reflection": "openai"}},
        ),
        Case(
            "config",
            "a model endpoint off the allow-list",
            "PATCH",
            "/v1/spaces/lab",
            BAD,
            json={"config": {"openai": {"base_url": "http://attacker.example/v1", "model": "m"}}},
        ),
        Case(
            "config",
            "the admin key as a model key",
            "PATCH",
            "/v1/spaces/lab",
            BAD,
            json={
                "config": {
                    "openai": {
                        "base_url": "http://127.0.0.1:9/v1",
                        "model": "m",
                        "api_key_env": "PHYSMEM_ADMIN_KEY",
                    }
                }
            },
        ),
        # Retries
        Case(
            "retry",
            "the same client_id and body again",
            "POST",
            exp,
            OK,
            json=step(client_id="fixed-1"),
        ),
        Case(
            "retry",
            "the same client_id, another body",
            "POST",
            exp,
            frozenset({409}),
            json=step(client_id="fixed-1", step=9),
        ),
        Case(
            "retry",
            "an episode ended twice",
            "POST",
            "/v1/spaces/lab/episodes/e1/end",
            OK,
            json={"success": True},
        ),
    ]
    return cases


_NASTY = [
    "NaN",
    "Infinity",
    "-Infinity",
    "1e400",
    "-1e400",
    '"\\u0000"',
    '"a\\u0000b"',
    '"\\ud800"',
    '"\\udfff x"',
    '"\\ud83d\\ude00"',
    "null",
    "true",
    "[]",
    "{}",
    '""',
    "-1",
    "0",
    "2147483648",
    "9223372036854775808",
    "1e308",
    "-0.0",
    '"' + "x" * 3000 + '"',
    _nest(10),
    _nest(70),
    _nest(1500),
    '{"a": {"b": {"c": {"d": {"e": 1}}}}}',
    '[1, "two", null, {"x": NaN}]',
    '"../../etc/passwd"',
    '"<script>"',
    '"\\n\\r\\t"',
    '{"\\u0000": 1}',
]
_SLOTS = {
    "experience": [
        "episode",
        "step",
        "client_id",
        "action",
        "action.type",
        "action.args",
        "action.text",
        "outcome",
        "outcome.success",
        "outcome.reward",
        "outcome.fail_tag",
        "outcome.error_code",
        "context",
        "symbolic_state",
        "symbolic_state.slot",
        "observation",
        "observation.keyframes",
        "observation.camera",
        "applied_principles",
    ],
    "rule": [
        "type",
        "statement",
        "actions",
        "when",
        "when.key",
        "when.op",
        "when.value",
        "expect",
        "confidence",
        "importance",
        "pinned",
        "support",
        "status",
    ],
    "config": ["config.n_max", "config.decay_gamma", "config.openai", "config.reflection", "task"],
    "import": [
        "principles",
        "history",
        "history.0.before",
        "history.0.at",
        "history.0.rule_id",
        "history.0.key_id",
    ],
}
_BASES: dict[str, dict[str, Any]] = {
    "experience": step(
        client_id="fuzz",
        action={"type": "insert", "args": {}, "text": "t"},
        outcome={"success": True, "reward": 1.0, "fail_tag": None, "error_code": 0},
        context={"task": "lab"},
        observation={"keyframes": [], "camera": "wrist"},
        applied_principles=[],
    ),
    "rule": {
        "type": "AVOID",
        "statement": "fuzz",
        "actions": ["insert"],
        "when": {"key": "slot", "op": "eq", "value": 1},
        "expect": "failure",
        "confidence": 0.5,
        "importance": 1.0,
        "pinned": False,
        "support": 0,
        "status": "active",
    },
    "config": {"config": {"n_max": 100, "decay_gamma": 0.9}, "task": {"name": "lab"}},
    "import": {
        "principles": [{"type": "AVOID", "statement": "imported", "actions": ["pick"]}],
        "history": [
            {"rule_id": "r", "change": "update", "at": "2026-01-01T00:00:00Z", "key_id": "k"}
        ],
    },
}
_TARGETS = {
    "experience": ("POST", "/v1/spaces/lab/experiences"),
    "rule": ("POST", "/v1/spaces/lab/hypotheses"),
    "config": ("PATCH", "/v1/spaces/lab"),
    "import": ("POST", "/v1/spaces/lab/import"),
}


def _put(body: Any, path: str, marker: str) -> None:
    parts = path.split(".")
    for part in parts[:-1]:
        body = body[int(part)] if isinstance(body, list) else body.setdefault(part, {})
        if not isinstance(body, dict | list):
            return
    last = parts[-1]
    if isinstance(body, list):
        body[int(last)] = marker
    else:
        body[last] = marker


def fuzz_cases(count: int, seed: int) -> list[Case]:
    """Valid bodies with one to three fields replaced by something nasty, and context reads
    whose state is."""
    chooser = random.Random(seed)
    cases: list[Case] = []
    for n in range(count):
        kind = chooser.choice([*_TARGETS, "state"])
        if kind == "state":
            value = chooser.choice(_NASTY)
            cases.append(
                Case(
                    "fuzz",
                    f"state {n}",
                    "GET",
                    "/v1/spaces/lab/context",
                    frozenset(range(200, 500)),
                    params={"state": '{"slot": ' + value + "}"},
                )
            )
            continue
        body = json.loads(json.dumps(_BASES[kind]))
        picks = chooser.sample(_SLOTS[kind], chooser.randint(1, 3))
        values = [chooser.choice(_NASTY) for _ in picks]
        for index, path in enumerate(picks):
            _put(body, path, f"@@{index}@@")
        text = json.dumps(body)
        for index, value in enumerate(values):
            text = text.replace(f'"@@{index}@@"', value)
        method, path = _TARGETS[kind]
        if kind == "experience":
            text = text.replace('"fuzz"', f'"fuzz-{n}"', 1)
        cases.append(
            Case(
                "fuzz", f"{kind} {n}", method, path, frozenset(range(200, 500)), content=_raw(text)
            )
        )
    return cases
