"""The client's models agree with the committed openapi.yaml."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from physmem_client import models
from pydantic import BaseModel

SPEC = yaml.safe_load((Path(__file__).resolve().parents[2] / "openapi.yaml").read_text())
SCHEMAS = SPEC["components"]["schemas"]

PAIRS = [
    (models.Action, "Action"),
    (models.Outcome, "Outcome"),
    (models.Experience, "ExperienceCreate"),
    (models.RecordResult, "RecordResult"),
    (models.StoredExperience, "ExperienceRead"),
    (models.TaskCard, "TaskCard"),
    (models.Space, "SpaceRead"),
    (models.Arm, "Arm"),
    (models.RuleDraft, "RuleCreate"),
    (models.RuleChanges, "RuleUpdate"),
    (models.Rule, "RuleRead"),
    (models.RuleChange, "RuleChangeRead"),
    (models.ServedRule, "ServedRule"),
    (models.Context, "ContextRead"),
    (models.EpisodeEnd, "EpisodeEndResult"),
    (models.ConsolidationReport, "ConsolidationReportRead"),
    (models.Transfer, "Transfer"),
    (models.ImportResult, "ImportResult"),
    (models.Stats, "StatsRead"),
    (models.ApiKey, "KeyCreated"),
    (models.RuleRecord, "RuleRecord"),
    (models.ChangeRecord, "ChangeRecord"),
]


@pytest.mark.parametrize(("model", "schema"), PAIRS, ids=[p[1] for p in PAIRS])
def test_fields_match_the_contract(model: type[BaseModel], schema: str) -> None:
    properties = set(SCHEMAS[schema]["properties"])
    fields = {name for name, info in model.model_fields.items() if not info.exclude}
    assert fields == properties, fields ^ properties
    required = set(SCHEMAS[schema].get("required", []))
    client_required = {n for n, info in model.model_fields.items() if info.is_required()}
    assert client_required <= required, client_required - required


def test_every_schema_a_client_needs_is_covered() -> None:
    covered = {schema for _, schema in PAIRS}
    wanted = {"ExperienceCreate", "RuleCreate", "RuleRead", "ContextRead", "SpaceRead"}
    assert wanted <= covered


def test_the_client_needs_no_server_code_and_no_numpy() -> None:
    import subprocess
    import sys

    code = (
        "import sys, physmem_client; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'service', 'numpy', 'sqlalchemy', 'fastapi', 'sklearn'}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
