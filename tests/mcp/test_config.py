"""The README's host configuration is valid JSON and starts `physmem mcp` as the CLI parses it."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from physmem_client.mcp import cli

from service.cli import main, parser

README = Path(__file__).resolve().parents[2] / "README.md"


def test_the_readme_host_config_names_a_command_the_cli_takes() -> None:
    block = re.search(
        r"<!-- mcp-config:start -->\n```json\n(.*?)```\n<!-- mcp-config:end -->",
        README.read_text(),
        re.S,
    )
    assert block, "README.md lost its MCP config markers"
    entry = json.loads(block.group(1))["mcpServers"]["physmem"]
    assert entry["command"] == "physmem"
    assert set(entry["env"]) == {"PHYSMEM_KEY"}
    args = parser().parse_args(entry["args"])
    assert (args.command, args.transport, args.space) == ("mcp", "stdio", "shelf")
    assert args.key is None  # the key comes from the environment, not the process list


def test_without_a_key_neither_command_starts(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("PHYSMEM_KEY", raising=False)
    assert main(["mcp", "--server", "http://127.0.0.1:9"]) == 2
    assert cli.main(["--server", "http://127.0.0.1:9", "--transport", "http"]) == 2
    said = capsys.readouterr().err.splitlines()
    assert said == ["physmem mcp: no key: pass --key or set PHYSMEM_KEY"] * 2
