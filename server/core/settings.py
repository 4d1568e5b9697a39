"""The one settings object; nothing else reads the environment."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, StringConstraints, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict
from sqlalchemy.engine import make_url

REPO_ROOT = Path(__file__).resolve().parents[2]
#: A web origin a Content-Security-Policy source may name: scheme, host (``*.`` for its
#: subdomains), optional port; nothing that could end the header or add a directive.
ORIGIN = r"^https?://(\*\.)?[A-Za-z0-9-]+(\.[A-Za-z0-9-]+)*(:[0-9]{1,5})?$"


def data_directory() -> Path:
    """Where this user's server data lives: ``$XDG_DATA_HOME/remotehri``, else
    ``~/.local/share/remotehri`` (an absolute path, whatever the working directory)."""
    xdg = os.environ.get("XDG_DATA_HOME", "")
    # The XDG spec says a relative value is invalid and must be ignored.
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".local" / "share"
    return base / "remotehri"


def default_database_url() -> str:
    """The SQLite file used when no database is named: outside every experiment folder, so
    the media route can never reach it (its folder is created when the database is opened)."""
    return f"sqlite:///{data_directory() / 'remotehri.sqlite3'}"


#: The default at import time, for help texts; ``Settings`` asks ``default_database_url()``.
DEFAULT_DATABASE_URL = default_database_url()
#: When live trials tick (``server.services.live.clock``): on the wall clock for participants,
#: in lock-step with the client for bots and tests.
ClockKind = Literal["wall", "lockstep"]
#: More worker processes than any machine this server is meant for has cores.
MAX_WORKERS = 64


class Settings(BaseSettings):
    """Server settings from ``REMOTEHRI_*`` environment variables (or the CLI).

    Outside ``development`` an admin token is required and must be long enough, so a deployed
    server never exposes the data download behind a guessable or missing secret.
    """

    model_config = SettingsConfigDict(env_prefix="REMOTEHRI_", extra="ignore")

    environment: Literal["development", "production", "test"] = "development"
    database_url: str = Field(default_factory=default_database_url)
    experiments: list[Path] = Field(default_factory=list)
    admin_token: str | None = None
    client_dist: Path = REPO_ROOT / "client" / "dist"
    #: Any request body (a trial's answer is at most a few kB; a long free-text survey some
    #: tens): FastAPI parses a JSON body on the event loop, so a bigger one would hold every
    #: live trial while it is read.
    max_body_bytes: int = Field(default=1024 * 1024, gt=0)
    #: A RemoteHRI client's answer or key-press batch (``/getNextStimulus``): far above a real
    #: one, small enough that parsing it never holds the server for long.
    legacy_max_body_bytes: int = Field(default=1024 * 1024, gt=0)
    cookie_secure: bool = False
    live_clock: ClockKind = "wall"
    #: Server processes ``remotehri serve`` forks (``server/workers.py``): more than one needs
    #: PostgreSQL. The per-address rate limits below are shared out among them.
    workers: int = Field(default=1, ge=1, le=MAX_WORKERS)
    #: Hosts of externally hosted stimulus media (``["https://media.example.org"]``), added to
    #: the Content-Security-Policy's img-src and media-src; by default media come from the
    #: server itself.
    media_origins: list[Annotated[str, StringConstraints(pattern=ORIGIN)]] = Field(
        default_factory=list
    )

    # Limits on what one client may take (README "Deploying": a reverse proxy can add stricter
    # ones). Rates are per address and generous: a lab's participants may share one NAT. They
    # are for the whole server: each of ``workers`` processes enforces its share of them.
    session_starts_per_minute: float = Field(default=60.0, gt=0)
    session_start_burst: int = Field(default=300, ge=1)
    admin_failures_per_minute: float = Field(default=10.0, gt=0)
    admin_failure_burst: int = Field(default=20, ge=1)
    #: New connections per address: a burst, then so many a second (a trusted proxy's are
    #: not counted: behind it, the address it forwards is, by the limits above).
    connection_burst: int = Field(default=1000, ge=1)
    connections_per_second: float = Field(default=50.0, gt=0)
    #: Addresses the rate limits remember (the least recently seen are forgotten first).
    rate_limit_addresses: int = Field(default=10_000, ge=1)
    #: Open connections (HTTP and websocket) beyond which new ones get a 503; lowered to what
    #: the process's file-descriptor limit allows.
    max_connections: int = Field(default=4096, ge=16)
    #: A connection must complete its request's headers within this (slowloris), and may send
    #: at most ``max_header_bytes`` of them.
    header_timeout_s: float = Field(default=10.0, gt=0)
    max_header_bytes: int = Field(default=64 * 1024, ge=4096)
    #: A request body must arrive within this, or the request gets a 408.
    body_timeout_s: float = Field(default=30.0, gt=0)
    #: An idle keep-alive connection is closed after this.
    keep_alive_timeout_s: int = Field(default=5, ge=1)
    #: The largest websocket message (the live protocol needs 64 KiB); a bigger frame is
    #: refused with close code 1009 before its payload is read.
    ws_max_message_bytes: int = Field(default=64 * 1024, ge=1024)
    #: Proxies whose X-Forwarded-For / X-Forwarded-Proto are believed (comma-separated
    #: addresses or networks, "*" for any): the rate limits count the address they name.
    forwarded_allow_ips: str = "127.0.0.1"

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


class UnsafeDatabaseLocation(ValueError):
    """A SQLite database file inside a folder whose media the server serves."""


def sqlite_file(database_url: str) -> Path | None:
    """The absolute, resolved path of the file a SQLite URL names; None for in-memory
    databases and other backends. A relative path is relative to the working directory, as
    SQLite opens it."""
    url = make_url(database_url)
    if url.get_backend_name() != "sqlite":
        return None
    name = url.database or ""
    if url.query.get("uri") in ("true", "1") and name.startswith("file:"):
        name = name.removeprefix("file:")
    if name in ("", ":memory:") or name.startswith(":memory:") or url.query.get("mode") == "memory":
        return None
    return Path(name).expanduser().resolve()


def check_database_location(database_url: str, served_folders: Iterable[Path]) -> None:
    """Raise ``UnsafeDatabaseLocation`` if the SQLite file lies in (or below) a served folder.

    ``/files/<slug>/`` serves media from each experiment's folder; a database there (with its
    ``-wal`` and ``-shm`` files beside it) holds every participant's ids and answers.
    """
    database = sqlite_file(database_url)
    if database is None:
        return
    for folder in served_folders:
        root = folder.resolve()
        if database.is_relative_to(root):
            raise UnsafeDatabaseLocation(
                f"the SQLite database {database} lies inside the experiment folder {root}, "
                f"whose media are served under /files/: keep it outside (the default is "
                f"{sqlite_file(default_database_url())}; name another with --database or "
                "REMOTEHRI_DATABASE_URL)"
            )
