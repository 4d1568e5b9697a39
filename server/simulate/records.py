"""What the bots are told to do and what they keep: the behaviour, each bot's record, the
run's metrics, and the error a simulation that cannot run raises."""

from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any

from server.bot_retry import (
    RetryPolicy,
    RetryTally,
)


class SimulationError(Exception):
    """The simulation cannot run (bad arguments, a non-loopback server, a server that fails)."""


@dataclass(frozen=True)
class BotBehaviour:
    """How the bots behave: think time, how often they re-post on purpose and reload, request
    limits, how they ride out errors (``retry``: connection errors, 5xx, 429 and dropped live
    connections are tried again with backoff for ``retry.retry_for_s``), and ``distortion``
    W: with probability W an interface-level action they produce (in a live trial through an
    assistive device or its emulation, or as a calibration answer) is replaced by a uniformly
    random one (Sec. 4.3.1); None: no user model at all."""

    think_s: tuple[float, float] = (0.0, 0.02)
    retry_probability: float = 0.15
    concurrent_retry_share: float = 0.4
    reload_probability: float = 0.1
    request_timeout_s: float = 30.0
    distortion: float | None = None
    retry: RetryPolicy = field(default_factory=RetryPolicy)


class _Unseen:
    """The response of a live trial the server stored while the connection was down: the
    bot never got its ``done``, so only the trial id can be checked."""

    def __repr__(self) -> str:
        return "<stored while the connection was down>"


UNSEEN = _Unseen()


@dataclass
class BotRecord:
    """What one bot did and what the server acknowledged to it (``posted``: trial index ->
    (trial id, response), the response ``UNSEEN`` when the bot could not see it)."""

    number: int
    url_params: dict[str, str]
    session_id: str | None = None
    token: str | None = None
    status: str = "waiting"
    trial_count: int | None = None
    posted: dict[int, tuple[str, Any]] = field(default_factory=dict)
    retries: int = 0
    reloads: int = 0
    live_trials: int = 0
    failure: str | None = None
    anomalies: list[str] = field(default_factory=list)

    @property
    def position(self) -> int | None:
        """How many of its trials the bot has answered."""
        return len(self.posted) if self.session_id is not None else None

    @property
    def external_id(self) -> str:
        return self.url_params["PROLIFIC_PID"]


@dataclass
class Metrics:
    """Request counts, latencies (seconds) by endpoint, unexpected HTTP errors by status and
    code, and the retries that rode out errors (``recovery``)."""

    requests: int = 0
    latencies: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    http_errors: Counter[str] = field(default_factory=Counter)
    recovery: RetryTally = field(default_factory=RetryTally)
