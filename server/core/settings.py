"""The one settings object; nothing else reads the environment."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_DATABASE_URL = "sqlite:///data/remotehri.sqlite3"
#: When live trials tick (``server.services.live.clock``): on the wall clock for participants,
#: in lock-step with the client for bots and tests.
ClockKind = Literal["wall", "lockstep"]


class Settings(BaseSettings):
    """Server settings from ``REMOTEHRI_*`` environment variables (or the CLI).

    Outside ``development`` an admin token is required and must be long enough, so a deployed
    server never exposes the data download behind a guessable or missing secret.
    """

    model_config = SettingsConfigDict(env_prefix="REMOTEHRI_", extra="ignore")

    environment: Literal["development", "production", "test"] = "development"
    database_url: str = DEFAULT_DATABASE_URL
    experiments: list[Path] = Field(default_factory=list)
    admin_token: str | None = None
    client_dist: Path = REPO_ROOT / "client" / "dist"
    max_body_bytes: int = 32 * 1024 * 1024
    cookie_secure: bool = False
    live_clock: ClockKind = "wall"

    @model_validator(mode="after")
    def _safe_outside_development(self) -> Settings:
        if self.environment == "production" and (
            not self.admin_token or len(self.admin_token) < 24
        ):
            raise ValueError(
                "REMOTEHRI_ADMIN_TOKEN must be set to at least 24 characters in production"
            )
        if self.environment == "production" and self.live_clock != "wall":
            # A lock-step client decides how fast its trial runs: fine for bots, never for
            # participants, whose worlds would take the CPU of everybody else's ticks.
            raise ValueError("REMOTEHRI_LIVE_CLOCK=lockstep is for bots and tests, not production")
        return self
