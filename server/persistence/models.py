"""Tables: experiment versions, participant sessions, trial results and session events."""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Any, ClassVar

from sqlalchemy import (
    JSON,
    BigInteger,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    UniqueConstraint,
    text,
)
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

JSONValue = JSON().with_variant(JSONB(), "postgresql")


def utcnow() -> datetime:
    return datetime.now(UTC)


class Base(DeclarativeBase):
    type_annotation_map: ClassVar[dict[Any, Any]] = {
        dict[str, Any]: JSONValue,
        list[Any]: JSONValue,
        Any: JSONValue,
    }


class ExperimentVersion(Base):
    """An Experiment.json as it was served; ``version`` is its canonical content hash."""

    __tablename__ = "experiment_versions"

    version: Mapped[str] = mapped_column(String(64), primary_key=True)
    slug: Mapped[str] = mapped_column(String(64), index=True)
    name: Mapped[str] = mapped_column(Text)
    document: Mapped[dict[str, Any]]
    source_path: Mapped[str | None] = mapped_column(Text)
    first_loaded_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)


class ParticipantSession(Base):
    """One participant's run through one experiment: their order, seed and position."""

    __tablename__ = "participant_sessions"
    __table_args__ = (
        # Each session of one person (Prolific or MTurk worker id) in one experiment is a
        # numbered attempt; two starts racing for the same number cannot both win.
        Index(
            "uq_sessions_external_attempt",
            "experiment_slug",
            "external_id",
            "attempt",
            unique=True,
            sqlite_where=text("external_id IS NOT NULL"),
            postgresql_where=text("external_id IS NOT NULL"),
        ),
    )

    pk: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    id: Mapped[str] = mapped_column(String(32), unique=True)
    token_hash: Mapped[str] = mapped_column(String(64))
    experiment_slug: Mapped[str] = mapped_column(String(64), index=True)
    experiment_version: Mapped[str] = mapped_column(ForeignKey("experiment_versions.version"))
    seed: Mapped[int] = mapped_column(BigInteger)
    condition: Mapped[str | None] = mapped_column(String(200))
    trial_order: Mapped[list[Any]]
    current_index: Mapped[int] = mapped_column(Integer, default=0)
    current_started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    status: Mapped[str] = mapped_column(String(16), default="active")
    external_id: Mapped[str | None] = mapped_column(String(200))
    #: 1 for a person's first session of the experiment, n for their n-th (a restart, or a
    #: start on another device under ``crossDeviceStart: "new-attempt"``).
    attempt: Mapped[int] = mapped_column(Integer, default=1, server_default=text("1"))
    #: The id of the same person's session this one followed (None for a first attempt).
    repeat_of: Mapped[str | None] = mapped_column(String(32))
    #: SHA-256 of the client's ``start_key``: a retried start that lost its answer finds it.
    start_key_hash: Mapped[str | None] = mapped_column(String(64), index=True)
    prolific_pid: Mapped[str | None] = mapped_column(String(200))
    study_id: Mapped[str | None] = mapped_column(String(200))
    prolific_session_id: Mapped[str | None] = mapped_column(String(200))
    worker_id: Mapped[str | None] = mapped_column(String(200))
    assignment_id: Mapped[str | None] = mapped_column(String(200))
    hit_id: Mapped[str | None] = mapped_column(String(200))
    url_params: Mapped[dict[str, Any]]
    user_agent: Mapped[str | None] = mapped_column(Text)
    via: Mapped[str] = mapped_column(String(16), default="api")
    started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    ended_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))


class TrialResult(Base):
    """A stored answer to one trial; at most one per (session, trial index)."""

    __tablename__ = "trial_results"
    __table_args__ = (UniqueConstraint("session_pk", "trial_index", name="uq_result_per_trial"),)

    pk: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    session_pk: Mapped[int] = mapped_column(ForeignKey("participant_sessions.pk"), index=True)
    trial_index: Mapped[int] = mapped_column(Integer)
    trial_id: Mapped[str] = mapped_column(String(200))
    trial_type: Mapped[str] = mapped_column(String(64))
    block_name: Mapped[str | None] = mapped_column(Text)
    response: Mapped[Any]
    rt_ms: Mapped[float | None] = mapped_column(Float)
    started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    ended_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    time_elapsed_ms: Mapped[float] = mapped_column(Float)
    client: Mapped[dict[str, Any]]
    experiment_version: Mapped[str] = mapped_column(String(64))
    #: Who produced ``response``: "server" (a live trial's result, measured by the server's
    #: run of the world) or "client" (whatever a browser posted: every passive answer, and a
    #: RemoteHRI client's own report of a live trial it ran itself).
    result_source: Mapped[str] = mapped_column(
        String(16), default="client", server_default=text("'client'")
    )


class SessionEvent(Base):
    """Something that happened in a session besides a result (resume, legacy key batches, ...)."""

    __tablename__ = "session_events"

    pk: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    session_pk: Mapped[int] = mapped_column(ForeignKey("participant_sessions.pk"), index=True)
    trial_index: Mapped[int | None] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(32))
    payload: Mapped[Any]
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    #: A key-press batch's attempt at its trial: 1, then one more for every resume of the
    #: session at that trial (a resumed RemoteHRI client runs the trial again from its start).
    #: None for other events.
    attempt: Mapped[int | None] = mapped_column(Integer)


class TrialStep(Base):
    """One tick of a live trial: time, world snapshot, input, command, mode and events, and
    for a shared-control trial the assistance's internals (belief, inferred goal, alpha, ...)."""

    __tablename__ = "trial_steps"
    __table_args__ = (
        UniqueConstraint("session_pk", "trial_index", "tick", name="uq_step_per_tick"),
    )

    pk: Mapped[int] = mapped_column(
        BigInteger().with_variant(Integer, "sqlite"), primary_key=True, autoincrement=True
    )
    session_pk: Mapped[int] = mapped_column(ForeignKey("participant_sessions.pk"))
    trial_index: Mapped[int] = mapped_column(Integer)
    tick: Mapped[int] = mapped_column(Integer)
    t: Mapped[float] = mapped_column(Float)
    snapshot: Mapped[dict[str, Any]]
    input: Mapped[dict[str, Any]]
    command: Mapped[dict[str, Any]]
    mode: Mapped[str | None] = mapped_column(String(64))
    events: Mapped[list[Any]]
    assistance: Mapped[dict[str, Any] | None]
    #: The session's attempt at the trial when the tick was logged: 1, one more for every
    #: resume of the session at that trial (as a key-press batch's ``SessionEvent.attempt``).
    attempt: Mapped[int | None] = mapped_column(Integer)


class LiveRun(Base):
    """Who runs a live trial now: a reconnect bumps ``generation`` and the older loop stops.

    It works across server processes because every flush of the older loop checks the
    generation inside its own transaction.
    """

    __tablename__ = "live_runs"

    session_pk: Mapped[int] = mapped_column(ForeignKey("participant_sessions.pk"), primary_key=True)
    trial_index: Mapped[int] = mapped_column(Integer, primary_key=True)
    generation: Mapped[int] = mapped_column(Integer, default=0)
    seed: Mapped[int] = mapped_column(BigInteger)
    connected_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
