"""ORM tables, one aggregate per module; importing this package registers them all."""

from service.models.api_key import ApiKey
from service.models.episode import Episode
from service.models.experience import Consequence, Experience
from service.models.history_import import ImportedChange
from service.models.keyframe import StoredKeyframe
from service.models.report import ConsolidationReport
from service.models.rule import Rule, RuleChange
from service.models.space import Space

__all__ = [
    "ApiKey",
    "Consequence",
    "ConsolidationReport",
    "Episode",
    "Experience",
    "ImportedChange",
    "Rule",
    "RuleChange",
    "Space",
    "StoredKeyframe",
]
