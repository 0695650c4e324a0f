"""Log lines people and log collectors read: ``event key=value ...``, or one JSON object a line.

An event is logged with :func:`event`; its fields travel on the record, so the text and the
JSON formatter render the same facts.
"""

from __future__ import annotations

import json
import logging
from datetime import UTC, datetime
from typing import Any, Literal

LogFormat = Literal["text", "json"]

_FIELDS = "physmem_fields"
_TEXT = "%(asctime)s %(levelname)s %(name)s %(message)s"


def event(logger: logging.Logger, name: str, **fields: object) -> None:
    """One INFO line: the event's name and its fields."""
    if logger.isEnabledFor(logging.INFO):
        logger.info(name, extra={_FIELDS: fields})


def _fields(record: logging.LogRecord) -> dict[str, object]:
    found: dict[str, object] = getattr(record, _FIELDS, {})
    return found


def _text_value(value: object) -> str:
    text = str(value)
    return json.dumps(text) if not text or any(c in text for c in ' "=\n') else text


class TextFormatter(logging.Formatter):
    def __init__(self) -> None:
        super().__init__(_TEXT)

    def format(self, record: logging.LogRecord) -> str:
        line = super().format(record)
        pairs = " ".join(f"{k}={_text_value(v)}" for k, v in _fields(record).items())
        return f"{line} {pairs}" if pairs else line


class JsonFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        line: dict[str, Any] = {
            "time": datetime.fromtimestamp(record.created, UTC).isoformat(timespec="milliseconds"),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
            **_fields(record),
        }
        if record.exc_info:
            line["exception"] = self.formatException(record.exc_info)
        return json.dumps(line, default=str)


def config(
    level: str, log_format: LogFormat, server: dict[str, Any] | None = None
) -> dict[str, Any]:
    """A ``logging.config.dictConfig`` for the ``physmem`` loggers, merged into ``server``
    (uvicorn's, so its workers set it up too); in JSON, the server's own lines are JSON too."""
    formatter = JsonFormatter if log_format == "json" else TextFormatter
    merged: dict[str, Any] = {"version": 1, "disable_existing_loggers": False, **(server or {})}
    formatters = dict(merged.get("formatters", {}))
    if log_format == "json":
        formatters = {name: {"()": JsonFormatter} for name in formatters}
    formatters["physmem"] = {"()": formatter}
    handlers = dict(merged.get("handlers", {}))
    handlers["physmem"] = {
        "class": "logging.StreamHandler",
        "formatter": "physmem",
        "stream": "ext://sys.stderr",
    }
    loggers = dict(merged.get("loggers", {}))
    loggers["physmem"] = {"handlers": ["physmem"], "level": level.upper(), "propagate": False}
    return {**merged, "formatters": formatters, "handlers": handlers, "loggers": loggers}
