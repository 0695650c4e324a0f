"""One typed settings object, read from the environment (``PHYSMEM_`` prefix) or ``.env``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, SecretStr
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="PHYSMEM_", env_file=".env", extra="ignore")

    host: str = Field(default="127.0.0.1", description="Address `physmem serve` binds")
    port: int = Field(default=8000, ge=1, le=65535, description="Port `physmem serve` binds")
    database_url: str = Field(default="", description="SQLAlchemy URL; empty means var/physmem.db")
    data_dir: Path = Field(default=Path("var"), description="Folder for the SQLite file and blobs")
    admin_key: SecretStr | None = Field(default=None, description="Bootstrap admin key secret")
    max_body_bytes: int = Field(default=1024 * 1024, ge=1024)
    keyframe_max_bytes: int = Field(
        default=512 * 1024, ge=1024, description="Largest inline keyframe image, decoded"
    )
    keyframe_sweep_seconds: float = Field(
        default=600.0, gt=0, description="How often files no experience refers to are removed"
    )
    keyframe_orphan_seconds: float = Field(
        default=3600.0,
        ge=0,
        description="A file no row counts (a failed write) is removed once untouched this long",
    )
    max_batch: int = Field(default=1000, ge=1, description="Experiences per batch POST")
    max_import: int = Field(default=5000, ge=1, description="Rules per import call")
    sqlite_synchronous: Literal["OFF", "NORMAL", "FULL", "EXTRA"] = "NORMAL"
    sqlite_busy_timeout_ms: int = Field(default=30_000, ge=0)
    reflection: Literal["induction", "openai"] = "induction"
    embedder: Literal["hashing", "minilm"] = "hashing"
    reflection_base_urls: list[str] = Field(
        default_factory=list,
        description="Model endpoints an openai space may use (a JSON list of base URLs; a "
        "space's base_url must be one of them or below one). Empty: none",
    )
    scheduler: bool = Field(default=True, description="Run background consolidation in-process")
    scheduler_tick_seconds: float = Field(default=5.0, gt=0)
    rate_limit_per_second: float = Field(default=200.0, ge=0, description="Per key; 0: off")
    rate_limit_burst: int = Field(default=400, ge=1)
    auth_failures_per_second: float = Field(
        default=1.0, ge=0, description="Failed key lookups per client address; 0: off"
    )
    auth_failure_burst: int = Field(default=20, ge=1)
    cors_origins: list[str] = Field(default_factory=list, description="Empty: CORS off")
    space_cache_seconds: float = Field(
        default=1.0,
        ge=0,
        description="How long a replica answers context from its copy of a space before "
        "reading the database again; writes through the same replica are seen at once. "
        "0: read it on every request",
    )
    worker_threads: int = Field(
        default=8,
        ge=1,
        description="Threads for database work per process (requests past them queue)",
    )
    log_level: str = "INFO"
    log_format: Literal["text", "json"] = Field(
        default="text", description="text: `event key=value ...` lines; json: one object a line"
    )

    @property
    def keyframe_dir(self) -> Path:
        """Inline keyframes; replicas on one PostgreSQL need this folder shared."""
        return self.data_dir / "keyframes"

    def resolved_database_url(self) -> str:
        if self.database_url:
            return self.database_url
        return f"sqlite:///{(self.data_dir / 'physmem.db').as_posix()}"
