"""The chat-completions client against a local server that speaks the protocol."""

from __future__ import annotations

import pytest
from physmem_client.chat import BadReply, Endpoint, EndpointUnavailable, complete

from tests.chat_server import Answer, chat_server

MESSAGES = [{"role": "user", "content": "hello"}]


def _endpoint(base_url: str, retries: int = 2) -> Endpoint:
    return Endpoint(base_url, "m", api_key="secret", max_retries=retries, backoff_seconds=0.01)


def test_a_reply_carries_its_text_and_token_usage() -> None:
    with chat_server() as chat:
        chat.script(Answer(text="pick up red", prompt_tokens=11, completion_tokens=3))
        reply = complete(
            _endpoint(chat.base_url), MESSAGES, max_tokens=8, temperature=0.0, json_mode=True
        )
        sent, headers = chat.requests[0], chat.headers[0]
    assert (reply.text, reply.prompt_tokens, reply.completion_tokens) == ("pick up red", 11, 3)
    assert reply.attempts == 1
    assert sent["response_format"] == {"type": "json_object"}
    assert sent["max_tokens"] == 8
    assert headers["Authorization"] == "Bearer secret"


def test_busy_answers_are_retried_after_the_time_the_server_asks() -> None:
    waits: list[float] = []
    with chat_server() as chat:
        chat.script(Answer(status=429, retry_after=1.5), Answer(status=503), Answer(text="ok"))
        reply = complete(
            _endpoint(chat.base_url),
            MESSAGES,
            max_tokens=8,
            temperature=0.0,
            json_mode=False,
            sleep=waits.append,
        )
    assert reply.text == "ok"
    assert reply.attempts == 3
    assert waits == [1.5, 0.02]  # Retry-After first, then the doubled backoff


def test_it_gives_up_after_its_retries_and_at_once_on_a_client_error() -> None:
    with chat_server() as chat:
        chat.script(Answer(status=500))
        with pytest.raises(EndpointUnavailable, match="after 2 attempts"):
            complete(
                _endpoint(chat.base_url, retries=1),
                MESSAGES,
                max_tokens=8,
                temperature=0.0,
                json_mode=False,
                sleep=lambda _: None,
            )
        chat.script(Answer(status=401))
        with pytest.raises(EndpointUnavailable, match="HTTP 401"):
            complete(
                _endpoint(chat.base_url),
                MESSAGES,
                max_tokens=8,
                temperature=0.0,
                json_mode=False,
                sleep=lambda _: None,
            )
        assert len(chat.requests) == 3


def test_an_answer_that_is_not_a_completion_is_refused() -> None:
    with chat_server() as chat:
        chat.script(Answer(raw=b'{"choices": []}'))
        with pytest.raises(BadReply):
            complete(
                _endpoint(chat.base_url), MESSAGES, max_tokens=8, temperature=0.0, json_mode=False
            )
