"""``remotehri simulate``: bot participants that take an experiment through the real HTTP API.

Each bot starts a session with its own ``PROLIFIC_PID``/``STUDY_ID``/``SESSION_ID``, then loops
GET state -> think (a short, bounded random delay) -> POST result until the session ends. To
exercise idempotency a bot sometimes re-posts a result it already stored (after the first
answer, or concurrently with it) and sometimes "reloads the page": it starts again with its
stored credentials in ``resume`` and reads the state. Neither may store anything twice.

Afterwards the stored data is checked against what the bots were told was stored: every
completed session must hold exactly one trial row per trial index ``0..trial_count-1``. In
``--database`` and temporary mode simulate starts the server itself with an admin token of its
own (a fresh random one, whatever ``REMOTEHRI_ADMIN_TOKEN`` says), reads the database directly
and also downloads the admin export and checks it the same way. With ``--server`` the admin
export endpoint is used when ``REMOTEHRI_ADMIN_TOKEN`` is set; without it, what the
participant side can see: each bot's session state (``GET /api/sessions/{id}`` with the bot's
own token), whose status, position and trial count must agree with what the bot was told.
That finds a lost result and a session not completed, but neither a duplicated row nor a
stored response that differs from the one posted; the report says so.

Bots only talk to loopback servers: they create real sessions.
"""

from __future__ import annotations

import asyncio
import io
import ipaddress
import json
import math
import os
import random
import secrets
import socket
import ssl
import subprocess
import sys
import tempfile
import time
import zipfile
from collections import Counter, defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO
from urllib.parse import urlsplit

import httpx

from server.bot_retry import (
    TRANSIENT_STATUSES,
    Backoff,
    GaveUp,
    RetryPolicy,
    RetryTally,
    retry_after_s,
)
from server.core.experiment_file import ExperimentFileError, load_experiment
from server.core.settings import ClockKind
from server.device_bots import distorted
from server.live_bots import can_drive, drive_live_trial
from server.simulate_progress import show_progress
from stimuli.interfaces.devices import INTERFACES, default_mapping
from stimuli.interfaces.modes import ModeSwitching

REPO_ROOT = Path(__file__).resolve().parents[1]

ACTIVE_TRIAL_TYPES = frozenset(
    {
        "grid-world",
        "grid-world-modes",
        "grid-world-se2-modes",
        "continuous-world",
        "continuous-world-dynamic",
        "robot-arm",
    }
)
# How often an optional question is left unanswered.
OMIT_OPTIONAL_PROBABILITY = 0.3
# The endpoints whose latencies are reported, in table order.
ENDPOINTS = ("experiment", "start", "resume", "state", "result")
MAX_PARTICIPANTS = 100_000
#: How long a bot keeps an idle connection: less than the server's keep-alive timeout (5 s).
KEEPALIVE_S = 2.0

_WORDS = ("robot", "smooth", "slow", "fast", "helpful", "clear", "moved", "goal", "easy", "hard")


class SimulationError(Exception):
    """The simulation cannot run (bad arguments, a non-loopback server, a server that fails)."""


# -- plausible answers --------------------------------------------------------------------------


def _text(rng: random.Random, words: int) -> str:
    return " ".join(rng.choice(_WORDS) for _ in range(words)).capitalize() + "."


def _number(question: dict[str, Any], rng: random.Random) -> int | float:
    """A number within ``min``..``max`` on the ``step`` grid (based at ``min``, else 0)."""
    given_min: float | None = question.get("min")
    given_max: float | None = question.get("max")
    step = question.get("step")
    initial = question.get("initial")
    if given_min is not None and given_max is not None:
        low, high = float(given_min), float(given_max)
    elif given_min is not None:
        low = float(given_min)
        high = low + 100.0
    elif given_max is not None:
        high = float(given_max)
        low = high - 100.0
    else:
        low = float(initial) if initial is not None else 0.0
        high = low + 100.0
    if not math.isfinite(high - low):
        # A range wider than the largest double: mix its ends (each term finite); every
        # double this large is a whole number, so any step divides it.
        t = rng.random()
        return low * (1 - t) + high * t
    if step is None or step <= 0:
        # Sliders and number fields move in whole units unless the range is narrower than one.
        step = 1.0 if high - low >= 1 else None
    if step is None:
        value = round(rng.uniform(low, high), 6)
    else:
        base = float(given_min) if given_min is not None else 0.0
        first = math.ceil((low - base) / step - 1e-9)
        last = math.floor((high - base) / step + 1e-9)
        value = low if first > last else base + rng.randint(first, last) * step
        # Rounding off the float noise of the step; past 1e15 a double has no decimals to
        # round (and round() overflows near the largest double).
        value = round(value, 10) if abs(value) < 1e15 else value
    value = min(max(value, low), high)
    return int(value) if value.is_integer() else value


def plausible_answer(question: dict[str, Any], rng: random.Random) -> Any:
    """An answer to one normalised question that its ``check_answer`` accepts."""
    kind = question.get("type", "text")
    options: list[Any] = list(question.get("options") or [])
    points = int(question.get("points") or 5)
    if kind == "text":
        return _text(rng, rng.randint(1, 3))
    if kind == "textarea":
        return _text(rng, rng.randint(4, 12))
    if kind in ("number", "slider"):
        return _number(question, rng)
    if kind in ("dropdown", "single"):
        return rng.choice(options)
    if kind == "multiple":
        chosen = set(rng.sample(range(len(options)), rng.randint(1, len(options))))
        return [option for i, option in enumerate(options) if i in chosen]
    if kind == "likert":
        return rng.randint(1, points)
    if kind == "likert-matrix":
        return {str(item["id"]): rng.randint(1, points) for item in question.get("items") or []}
    return _text(rng, 2)


def plausible_answers(questions: list[dict[str, Any]], rng: random.Random) -> dict[str, Any]:
    """``answers`` for a question list: every required question, optional ones only sometimes."""
    answers: dict[str, Any] = {}
    for question in questions:
        if not question.get("required", True) and rng.random() < OMIT_OPTIONAL_PROBABILITY:
            continue
        answers[str(question["id"])] = plausible_answer(question, rng)
    return answers


def active_trial_response(trial: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """The response to an active trial the server does not simulate (RemoteHRI's own client
    simulates it in the browser): the bot reports it skipped. Live trials are driven by
    ``server.live_bots`` instead."""
    return {"skipped": True}


def plausible_prompted_trials(
    spec: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> list[dict[str, Any]]:
    """Sec. 4.4.2's prompted trials: every prompt once per block.

    Without a ``distortion`` each prompt is answered with any choice or timed out (one in ten).
    With ``distortion`` W the participant follows the delta-plus-uniform model of Sec. 4.3.1:
    the right answer (f(a) of the device's default mapping for the internal model, the
    prompted phi_i itself for the input distortion) with probability 1 - W, else a uniform
    draw from the choices; the calibration then fits what the live trials' bots do.
    """
    prompts: list[str] = list(spec.get("prompts") or [])
    choices: list[str] = list(spec.get("choices") or [])
    limit_ms = float(spec.get("timeLimit", 5.0)) * 1000
    right = _right_answers(spec) if distortion is not None else {}
    trials = []
    for _ in range(int(spec.get("blocks", 1))):
        for prompt in rng.sample(prompts, len(prompts)):
            if distortion is not None and choices:
                answer: str | None = distorted(right.get(prompt, prompt), choices, distortion, rng)
            else:
                answer = None if rng.random() < 0.1 or not choices else rng.choice(choices)
            trials.append(
                {
                    "prompt": prompt,
                    "response": answer,
                    "rt_ms": limit_ms if answer is None else round(rng.uniform(300, limit_ms), 1),
                }
            )
    return trials


def _right_answers(spec: dict[str, Any]) -> dict[str, str]:
    """The true f of a calibration's device, a -> phi (the internal-model prompts' answers):
    the served ``truth``, or f under the device's default paradigm for a spec without it."""
    device = str(spec.get("device", "sip-and-puff"))
    if spec.get("protocol") != "internal-model" or device not in INTERFACES:
        return {}
    truth = spec.get("truth")
    if isinstance(truth, dict) and truth:
        return {str(a): str(phi) for a, phi in truth.items()}
    switching = ModeSwitching(3, INTERFACES[device].default_paradigm)
    return dict(default_mapping(device, switching).pairs)


def plausible_device_check(spec: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """A device check (``stimuli.specs.device_check``) by a participant with a standard
    gamepad (none for a ``keys`` device) who leaves the settings as the check shows them, so
    later trials run with the check's own dead zone or thresholds."""
    device: dict[str, Any] = spec.get("input") or {}
    kind = device.get("device")
    if kind == "keys":
        return {"detected": False, "gamepad": None, "settings": {}, "restOffset": [], "samples": 0}
    settings: dict[str, Any] = {}
    if spec.get("adjustable", True) and kind == "gamepad-joystick":
        settings = {"deadZone": device["deadZone"]}
    elif spec.get("adjustable", True) and kind == "gamepad-pressure":
        settings = {"thresholds": device["thresholds"], "axis": device["axis"]}
    axes = max(4, int(device.get("axis", 0)) + 1, *(int(a) + 1 for a in device.get("axes", [])))
    return {
        "detected": True,
        "gamepad": {
            "id": "Simulated gamepad (STANDARD GAMEPAD)",
            "mapping": "standard",
            "axes": axes,
            "buttons": 17,
        },
        "settings": settings,
        "restOffset": [round(rng.uniform(-0.02, 0.02), 4) for _ in range(axes)],
        "samples": rng.randint(100, 600),
    }


def plausible_response(
    trial: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> Any:
    """A response to ``trial`` (the ``trial`` object of SessionState) the server accepts.

    Consent is agreed to, text is read (``{}``), questions get ``plausible_answers``, media
    responses say the media played to the end, active trials are skipped, calibration prompts
    are answered by ``plausible_prompted_trials`` (with ``distortion``), device checks by
    ``plausible_device_check``.
    """
    spec: dict[str, Any] = trial.get("spec") or {}
    kind = str(trial.get("trial_type") or spec.get("stimulusType") or "")
    if kind in ACTIVE_TRIAL_TYPES:
        return active_trial_response(trial, rng)
    if kind == "consent":
        return {"agreed": True}
    if kind == "text-display":
        return {}
    if kind == "assistance-tuning":
        cues = spec.get("cues") or ["more"]
        count = rng.randint(int(spec.get("minCues", 0)), int(spec.get("maxCues", 1)))
        return {"cues": [rng.choice(cues) for _ in range(count)]}
    if kind == "interface-calibration":
        return {"trials": plausible_prompted_trials(spec, rng, distortion)}
    if kind == "device-check":
        return plausible_device_check(spec, rng)
    response: dict[str, Any] = {"answers": plausible_answers(spec.get("questions") or [], rng)}
    if kind in ("audio", "video"):
        response["media"] = {"ended": True, "played_s": round(rng.uniform(1.0, 30.0), 2)}
    return response


# -- the bots ------------------------------------------------------------------------------------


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


@dataclass
class Verification:
    """The stored data compared with what the bots were told was stored."""

    source: str
    sessions: int = 0
    trial_rows: int = 0
    lost: int = 0
    duplicated: int = 0
    altered: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems and not (self.lost or self.duplicated or self.altered)

    def line(self) -> str:
        """``verified: N sessions, M trial rows, 0 lost, 0 duplicated`` (or NOT verified …)."""
        head = "verified" if self.ok else "NOT verified"
        text = (
            f"{head}: {self.sessions} sessions, {self.trial_rows} trial rows, "
            f"{self.lost} lost, {self.duplicated} duplicated"
        )
        return text + (f", {self.altered} altered" if self.altered else "") + f" ({self.source})"


def percentile(values: list[float], q: float) -> float:
    """The ``q``-th percentile (0..100) of ``values`` by linear interpolation; nan when empty."""
    if not values:
        return math.nan
    ordered = sorted(values)
    position = (len(ordered) - 1) * q / 100.0
    below = math.floor(position)
    above = min(below + 1, len(ordered) - 1)
    return ordered[below] + (ordered[above] - ordered[below]) * (position - below)


@dataclass
class SimulationReport:
    """The outcome of a simulation: counts, latencies, problems seen, and the verification."""

    slug: str
    base_url: str
    backend: str
    seed: int
    participants: int
    concurrency: int
    duration_s: float
    timed_out: bool
    metrics: Metrics
    bots: list[BotRecord]
    verification: Verification | None = None
    notes: list[str] = field(default_factory=list)
    interrupted: bool = False

    @property
    def started(self) -> int:
        return sum(bot.session_id is not None for bot in self.bots)

    @property
    def completed(self) -> int:
        return sum(bot.status == "completed" for bot in self.bots)

    @property
    def results_posted(self) -> int:
        return sum(len(bot.posted) for bot in self.bots)

    @property
    def retries(self) -> int:
        return sum(bot.retries for bot in self.bots)

    @property
    def reloads(self) -> int:
        return sum(bot.reloads for bot in self.bots)

    @property
    def requests_per_s(self) -> float:
        return self.metrics.requests / self.duration_s if self.duration_s > 0 else math.nan

    def latency_ms(self, endpoint: str, q: float) -> float:
        """The ``q``-th percentile latency of ``endpoint`` in milliseconds."""
        return percentile(self.metrics.latencies.get(endpoint, []), q) * 1000.0

    @property
    def problems(self) -> list[str]:
        """Everything that went wrong during the run (not the verification)."""
        found: list[str] = []
        if self.interrupted:
            found.append(f"interrupted (Ctrl-C) after {self.duration_s:.1f} s: a partial run")
        if self.timed_out:
            found.append(f"the run hit its time limit after {self.duration_s:.1f} s")
        for bot in self.bots:
            who = f"participant {bot.number} ({bot.session_id or 'no session'})"
            found += [f"{who}: {anomaly}" for anomaly in bot.anomalies]
            if bot.failure:
                found.append(f"{who} failed: {bot.failure}")
            elif bot.session_id is None:
                found.append(f"participant {bot.number} never started ({bot.status})")
            elif bot.status != "completed":
                found.append(
                    f"{who} did not complete: {bot.status} after {len(bot.posted)} of "
                    f"{bot.trial_count if bot.trial_count is not None else '?'} trials"
                )
        if self.metrics.http_errors:
            errors = ", ".join(f"{k}: {n}" for k, n in sorted(self.metrics.http_errors.items()))
            found.append(f"unexpected HTTP errors ({errors})")
        return found

    @property
    def ok(self) -> bool:
        """No problems in the run and, when verified, nothing lost, duplicated or altered."""
        return not self.problems and (self.verification is None or self.verification.ok)

    def summary(self) -> str:
        """The summary table printed by ``remotehri simulate``."""
        errors = (
            ", ".join(f"{k}: {n}" for k, n in sorted(self.metrics.http_errors.items())) or "none"
        )
        lines = [
            f"remotehri simulate: {self.slug} on {self.backend} at {self.base_url} "
            f"(seed {self.seed})",
            f"  participants  {self.started} started, {self.completed} completed "
            f"of {self.participants} (concurrency {self.concurrency})",
            f"  results       {self.results_posted} posted, {self.retries} deliberate re-posts, "
            f"{self.reloads} reloads",
            f"  recovery      {self.metrics.recovery.line()}",
            f"  requests      {self.metrics.requests} in {self.duration_s:.2f} s "
            f"= {self.requests_per_s:.1f} requests/s",
            f"  HTTP errors   {errors}",
            "",
            f"  {'endpoint':<12}{'requests':>9}{'p50 ms':>9}{'p90 ms':>9}{'p99 ms':>9}",
        ]
        for endpoint in ENDPOINTS:
            samples = self.metrics.latencies.get(endpoint, [])
            if samples:
                lines.append(
                    f"  {endpoint:<12}{len(samples):>9}"
                    + "".join(f"{self.latency_ms(endpoint, q):>9.1f}" for q in (50, 90, 99))
                )
        return "\n".join(lines)


class _BotFailure(Exception):
    """A bot cannot go on (an unexpected answer from the server)."""


def _error_code(response: httpx.Response) -> str:
    try:
        detail = response.json().get("detail")
    except (ValueError, AttributeError):
        return ""
    return str(detail.get("code", "")) if isinstance(detail, dict) else ""


def _ok(response: httpx.Response, what: str) -> dict[str, Any]:
    """The JSON body of a 200 response, or a bot failure that describes the answer."""
    if response.status_code != 200:
        raise _BotFailure(f"{what}: HTTP {response.status_code} {response.text[:400]}")
    data: dict[str, Any] = response.json()
    return data


class _Run:
    """One simulation against one base URL: settings and metrics shared by all its bots."""

    def __init__(
        self, base_url: str, slug: str, run_id: str, behaviour: BotBehaviour, concurrency: int
    ) -> None:
        self.base_url = base_url
        self.slug = slug
        self.run_id = run_id
        self.behaviour = behaviour
        self.metrics = Metrics()
        self.slots = asyncio.Semaphore(concurrency)
        self.reloads_allowed = True
        # One TLS context for every client: building one per client costs tens of ms.
        self._tls = ssl.create_default_context()

    def client(self) -> httpx.AsyncClient:
        """An HTTP client of its own for one bot (one small pool, like one browser).

        A single shared pool gets slow with many connections (httpcore scans every connection
        for every request), which would measure the client instead of the server. Idle
        connections are dropped before uvicorn's 5 s keep-alive timeout closes them: a request
        sent on a connection the server is closing that moment fails with a ReadError (seen
        with 50 bots on a loaded machine).
        """
        return httpx.AsyncClient(
            base_url=self.base_url,
            timeout=self.behaviour.request_timeout_s,
            limits=httpx.Limits(
                max_connections=4, max_keepalive_connections=2, keepalive_expiry=KEEPALIVE_S
            ),
            headers={"User-Agent": "remotehri-simulate/1"},
            verify=self._tls,
        )

    async def call(
        self,
        client: httpx.AsyncClient,
        endpoint: str,
        method: str,
        path: str,
        body: Any = None,
        token: str | None = None,
        backoff: Backoff | None = None,
    ) -> httpx.Response:
        """One request, timed. Transport errors, 5xx and 429 answers are tried again with the
        behaviour's backoff (``backoff``: the caller's, to learn whether it retried) until
        they have failed for ``retry.retry_for_s``; then a bot failure. Every request the bots
        send is idempotent (a result re-posted for its trial index stores nothing new, a
        start names its participant), so a retry of one the server did carry out is harmless.

        Retried errors count in ``metrics.recovery``; a 500 (a server bug, not an outage) also
        counts as an unexpected HTTP error, as does every other 4xx and 5xx answer returned.
        """
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        backoff = backoff or self.backoff(f"{method} {path}")
        while True:
            began = time.perf_counter()
            self.metrics.requests += 1
            retry_after: float | None = None
            try:
                response = await client.request(method, path, json=body, headers=headers)
            except httpx.TransportError as error:
                reason, detail = type(error).__name__, f"{type(error).__name__}: {error}"
            else:
                self.metrics.latencies[endpoint].append(time.perf_counter() - began)
                status = response.status_code
                if status >= 400 and status not in TRANSIENT_STATUSES:
                    key = f"{status} {_error_code(response)}".strip()
                    self.metrics.http_errors[key] += 1
                if status < 500 and status != 429:
                    return response
                reason, detail = f"HTTP {status}", f"HTTP {status} {response.text[:300]}"
                retry_after = retry_after_s(response.headers.get("Retry-After"))
            try:
                await backoff.pause(reason, retry_after, detail)
            except GaveUp as error:
                raise _BotFailure(str(error)) from None

    def backoff(self, what: str) -> Backoff:
        """A fresh retry budget for one operation, counted in the run's ``recovery``."""
        return Backoff(self.behaviour.retry, self.metrics.recovery, what)

    async def experiment_policy(self) -> str:
        """The experiment's resume policy (bots reload only under ``resume``)."""
        async with self.client() as client:
            response = await self.call(client, "experiment", "GET", f"/api/experiments/{self.slug}")
        if response.status_code == 404:
            raise SimulationError(f"the server does not serve an experiment {self.slug!r}")
        if response.status_code != 200:
            raise SimulationError(f"GET /api/experiments/{self.slug}: HTTP {response.status_code}")
        return str(response.json().get("resume_policy", "resume"))

    async def bot(self, record: BotRecord, rng: random.Random) -> None:
        """Run one bot to the end of its session; failures are kept in ``record``."""
        async with self.slots, self.client() as client:
            try:
                await _Bot(self, client, record, rng).participate()
            except _BotFailure as failure:
                record.status = "failed"
                record.failure = str(failure)
            except asyncio.CancelledError:
                if record.status not in ("completed", "failed"):
                    record.status = "stopped"
                raise


class _Bot:
    """One bot participant: its HTTP client, its answers' random source and its record."""

    def __init__(
        self, run: _Run, client: httpx.AsyncClient, record: BotRecord, rng: random.Random
    ) -> None:
        self.run = run
        self.client = client
        self.record = record
        self.rng = rng

    async def _call(
        self,
        endpoint: str,
        method: str,
        path: str,
        body: Any = None,
        auth: bool = True,
        backoff: Backoff | None = None,
    ) -> httpx.Response:
        token = self.record.token if auth else None
        return await self.run.call(self.client, endpoint, method, path, body, token, backoff)

    async def _state(self) -> dict[str, Any]:
        response = await self._call("state", "GET", f"/api/sessions/{self.record.session_id}")
        return _ok(response, "GET state")

    async def participate(self) -> None:
        """Start a session and answer trial after trial until the session is no longer active."""
        record, rng, behaviour = self.record, self.rng, self.run.behaviour
        path = f"/api/experiments/{self.run.slug}/sessions"
        starting = self.run.backoff(f"POST {path}")
        response = await self._call(
            "start",
            "POST",
            path,
            # The start key is re-sent with every retry of this start: one whose first
            # answer was lost gets back the session it made.
            {
                "url_params": record.url_params,
                "resume": None,
                "start_key": secrets.token_urlsafe(24),
            },
            auth=False,
            backoff=starting,
        )
        # A retried start may find the session its lost first attempt created (or be refused
        # under resume policy "block").
        started = _ok(response, "start (retried)" if starting.retried else "start")
        record.session_id, record.token = started["session_id"], started["token"]
        record.status = "active"
        if started.get("resumed") and not starting.retried:
            record.anomalies.append("the first start with a new PROLIFIC_PID says resumed=true")
        state = await self._state()
        trial_count = int(state["trial_count"])
        record.trial_count = trial_count
        limit = 2 * trial_count + 5
        for _step in range(limit):
            if state["status"] != "active":
                break
            trial = state.get("trial")
            if trial is None:
                raise _BotFailure(f"state of an active session has no trial: {state}")
            await asyncio.sleep(rng.uniform(*behaviour.think_s))
            if trial.get("active") and can_drive(str(trial["trial_type"])):
                try:
                    summary, _ = await drive_live_trial(
                        self.run.base_url,
                        str(record.session_id),
                        str(record.token),
                        trial,
                        rng,
                        distortion=behaviour.distortion,
                        retry=behaviour.retry,
                        tally=self.run.metrics.recovery,
                    )
                except GaveUp as error:
                    raise _BotFailure(str(error)) from None
                except Exception as error:
                    raise _BotFailure(f"live trial {trial['trial_index']}: {error}") from error
                record.posted[int(trial["trial_index"])] = (
                    str(trial["trial_id"]),
                    UNSEEN if summary is None else summary,
                )
                record.live_trials += 1
                state = await self._state()
                continue
            response_value = plausible_response(trial, rng, behaviour.distortion)
            body = {
                "trial_index": trial["trial_index"],
                "trial_id": trial["trial_id"],
                "response": response_value,
                "rt_ms": round(rng.uniform(300.0, 5000.0), 1),
                "client": {"simulated": True, "bot": record.number, "run": self.run.run_id},
            }
            after = await self._post_result(body)
            record.posted[int(trial["trial_index"])] = (str(trial["trial_id"]), response_value)
            if self.run.reloads_allowed and rng.random() < behaviour.reload_probability:
                await self._reload()
            state = await self._state()
            if (state["trial_index"], state["status"]) != (after["trial_index"], after["status"]):
                record.anomalies.append(
                    f"after trial {trial['trial_index']} POST said trial {after['trial_index']} "
                    f"({after['status']}) but GET state says {state['trial_index']} "
                    f"({state['status']})"
                )
        else:
            if state["status"] == "active":
                raise _BotFailure(f"no progress after {limit} steps (at {state['trial_index']})")
        record.status = str(state["status"])
        if record.status == "completed" and state["trial_index"] != trial_count:
            record.anomalies.append(
                f"completed at trial index {state['trial_index']} of {trial_count}"
            )

    async def _post(self, body: dict[str, Any]) -> dict[str, Any]:
        path = f"/api/sessions/{self.record.session_id}/results"
        response = await self._call("result", "POST", path, body)
        return _ok(response, f"POST result of trial {body['trial_index']}")

    async def _post_result(self, body: dict[str, Any]) -> dict[str, Any]:
        """Post a result; sometimes twice at once, sometimes again afterwards (a retry)."""
        record = self.record
        roll = self.rng.random()
        retry = self.run.behaviour.retry_probability
        if roll < retry * self.run.behaviour.concurrent_retry_share:
            outcomes = await asyncio.gather(
                self._post(body), self._post(body), return_exceptions=True
            )
            record.retries += 1
            for outcome in outcomes:
                if isinstance(outcome, BaseException):
                    raise outcome
            first, second = outcomes
            assert isinstance(first, dict) and isinstance(second, dict)
            if (first["trial_index"], first["status"]) != (second["trial_index"], second["status"]):
                record.anomalies.append(
                    f"two concurrent posts of trial {body['trial_index']} answered trial "
                    f"{first['trial_index']} and {second['trial_index']}"
                )
            return max(first, second, key=lambda s: int(s["trial_index"]))
        after = await self._post(body)
        if roll < retry:
            record.retries += 1
            again = await self._post(body)
            if (again["trial_index"], again["status"]) != (after["trial_index"], after["status"]):
                record.anomalies.append(
                    f"re-posting trial {body['trial_index']} moved the session from trial "
                    f"{after['trial_index']} ({after['status']}) to {again['trial_index']} "
                    f"({again['status']})"
                )
        return after

    async def _reload(self) -> None:
        """Start again with the stored credentials, as a reloaded browser tab does."""
        record = self.record
        response = await self._call(
            "resume",
            "POST",
            f"/api/experiments/{self.run.slug}/sessions",
            {
                "url_params": record.url_params,
                "resume": {"session_id": record.session_id, "token": record.token},
            },
            auth=False,
        )
        data = _ok(response, "reload (start with resume)")
        record.reloads += 1
        if data["session_id"] != record.session_id or not data["resumed"]:
            raise _BotFailure(
                f"reloading session {record.session_id} with its credentials gave session "
                f"{data['session_id']} (resumed={data['resumed']})"
            )
        record.token = data["token"]


def _checked(behaviour: BotBehaviour) -> BotBehaviour:
    w = behaviour.distortion
    if w is not None and not (math.isfinite(w) and 0.0 <= w <= 1.0):
        raise SimulationError(f"distortion must be between 0 and 1, not {w}")
    problems = behaviour.retry.problems()
    if problems:
        raise SimulationError("retry: " + "; ".join(problems))
    return behaviour


async def simulate_async(
    base_url: str,
    slug: str,
    participants: int = 10,
    concurrency: int = 10,
    seed: int | None = None,
    timeout_s: float = 600.0,
    behaviour: BotBehaviour | None = None,
    backend: str | None = None,
    progress: TextIO | None = None,
) -> SimulationReport:
    """Run ``participants`` bots (``concurrency`` at a time) against a server; no verification.

    ``base_url`` must be a loopback URL. The run stops after ``timeout_s``: bots still going
    are cancelled and reported as timed out. Cancelled (Ctrl-C under ``asyncio.run``), it
    returns the partial report, marked ``interrupted``. With ``progress`` a live line of how
    far the bots are goes there.
    """
    base_url = check_loopback(base_url)
    if not 1 <= participants <= MAX_PARTICIPANTS:
        raise SimulationError(f"participants must be between 1 and {MAX_PARTICIPANTS}")
    if concurrency < 1:
        raise SimulationError("concurrency must be at least 1")
    concurrency = min(concurrency, participants)
    behaviour = _checked(behaviour or BotBehaviour())
    seed = secrets.randbits(32) if seed is None else seed
    master = random.Random(seed)
    run_id = secrets.token_hex(4)
    run = _Run(base_url, slug, run_id, behaviour, concurrency)
    async with run.client() as client:
        try:
            health = await client.get("/api/health")
        except httpx.TransportError as error:
            raise SimulationError(f"no server answers at {base_url}: {error}") from error
    if backend is None:
        backend = str(health.json().get("database", "?")) if health.status_code == 200 else "?"
    policy = await run.experiment_policy()
    run.reloads_allowed = policy == "resume"
    bots = [
        BotRecord(
            number=n,
            url_params={
                "PROLIFIC_PID": f"sim-{run_id}-{n:05d}",
                "STUDY_ID": f"sim-study-{run_id}",
                "SESSION_ID": f"sim-{run_id}-{n:05d}-{secrets.token_hex(3)}",
            },
        )
        for n in range(participants)
    ]
    began = time.perf_counter()
    tasks = [
        asyncio.create_task(run.bot(bot, random.Random(master.getrandbits(64)))) for bot in bots
    ]
    shown = [asyncio.create_task(show_progress(bots, began, progress))] if progress else []
    interrupted = False
    try:
        _done, pending = await asyncio.wait(tasks, timeout=timeout_s)
    except asyncio.CancelledError:
        interrupted, pending = True, {task for task in tasks if not task.done()}
    for task in (*pending, *shown):
        task.cancel()
    await asyncio.gather(*pending, *shown, return_exceptions=True)
    duration = time.perf_counter() - began
    report = SimulationReport(
        slug=slug,
        base_url=base_url,
        backend=backend,
        seed=seed,
        participants=participants,
        concurrency=concurrency,
        duration_s=duration,
        timed_out=bool(pending) and not interrupted,
        metrics=run.metrics,
        bots=bots,
        interrupted=interrupted,
    )
    if not run.reloads_allowed:
        report.notes.append(f"resume policy {policy!r}: the bots did not reload")
    return report


# -- verification -------------------------------------------------------------------------------


def verify_rows(
    bots: list[BotRecord],
    sessions: list[dict[str, Any]],
    trials: list[dict[str, Any]],
    source: str,
) -> Verification:
    """Compare session and trial rows (export rows) with what the bots were told was stored.

    A completed session must hold exactly one row per index ``0..trial_count-1``; every result
    a bot got a 200 for must be stored with the response it sent; a bot's PROLIFIC_PID must
    have exactly one (non-abandoned) session.
    """
    check = Verification(source)
    by_id = {str(row["session_id"]): row for row in sessions}
    per_external = Counter(
        row.get("external_id") for row in sessions if row.get("status") != "abandoned"
    )
    rows_of: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in trials:
        rows_of[str(row["session_id"])].append(row)
    for bot in bots:
        if bot.session_id is None:
            continue
        session = by_id.get(bot.session_id)
        if session is None:
            check.lost += max(len(bot.posted), 1)
            check.problems.append(f"session {bot.session_id} (participant {bot.number}) is missing")
            continue
        check.sessions += 1
        sessions_of_person = per_external[bot.external_id]
        if sessions_of_person != 1:
            check.duplicated += max(sessions_of_person - 1, 0)
            check.problems.append(
                f"PROLIFIC_PID {bot.external_id} has {sessions_of_person} sessions, expected 1"
            )
        rows = rows_of.get(bot.session_id, [])
        check.trial_rows += len(rows)
        counts = Counter(int(row["trial_index"]) for row in rows)
        for index, count in sorted(counts.items()):
            if count > 1:
                check.duplicated += count - 1
                check.problems.append(f"session {bot.session_id}: trial {index} stored {count}x")
        trial_count = int(session["trial_count"])
        completed = session["status"] == "completed"
        if bot.status == "completed" and not completed:
            check.problems.append(
                f"session {bot.session_id} was completed for the bot but is {session['status']}"
            )
        if bot.trial_count is not None and bot.trial_count != trial_count:
            check.problems.append(
                f"session {bot.session_id}: the bot saw {bot.trial_count} trials, "
                f"the data has {trial_count}"
            )
        expected = set(range(trial_count)) if completed or bot.status == "completed" else set()
        expected |= set(bot.posted)
        missing = sorted(expected - set(counts))
        if missing:
            check.lost += len(missing)
            check.problems.append(f"session {bot.session_id}: no row for trial(s) {missing}")
        extra = sorted(i for i in counts if not 0 <= i < trial_count)
        if extra:
            check.duplicated += len(extra)
            check.problems.append(f"session {bot.session_id}: rows beyond the session {extra}")
        stored = {int(row["trial_index"]): row for row in rows}
        for index, (trial_id, response) in sorted(bot.posted.items()):
            found = stored.get(index)
            if found is not None and (
                found["trial_id"] != trial_id
                or (response is not UNSEEN and found["response"] != response)
            ):
                check.altered += 1
                check.problems.append(
                    f"session {bot.session_id}: trial {index} stored {found['trial_id']} "
                    f"{found['response']!r}, the bot sent {trial_id} {response!r}"
                )
    return check


PARTICIPANT_SIDE = (
    "participant API; no admin token: duplicated rows and stored responses not checked"
)


def verify_through_sessions(base_url: str, bots: list[BotRecord]) -> Verification:
    """What the participant side can see, without an admin token: every bot's session state
    (``GET /api/sessions/{id}`` with the bot's own token). A completed bot's session must be
    completed at its last trial, any other's at the position of the results it got a 200 for;
    the trial count must be the one the bot saw. A lost result shows as a position short of
    the bot's; a duplicated row (the state counts positions, not rows) and a stored response
    other than the posted one are not visible here (the source says so)."""
    check = Verification(PARTICIPANT_SIDE)
    with httpx.Client(base_url=check_loopback(base_url), timeout=30) as client:
        for bot in bots:
            if bot.session_id is None or bot.token is None:
                continue
            try:
                response = client.get(
                    f"/api/sessions/{bot.session_id}",
                    headers={"Authorization": f"Bearer {bot.token}"},
                )
            except httpx.TransportError as error:
                check.problems.append(f"session {bot.session_id}: GET state failed: {error}")
                continue
            if response.status_code != 200:
                check.lost += max(len(bot.posted), 1)
                check.problems.append(
                    f"session {bot.session_id} (participant {bot.number}): GET state answered "
                    f"HTTP {response.status_code}: {response.text[:200]}"
                )
                continue
            state = response.json()
            check.sessions += 1
            trial_count = int(state["trial_count"])
            position = trial_count if state["status"] == "completed" else int(state["trial_index"])
            check.trial_rows += position
            if bot.trial_count is not None and bot.trial_count != trial_count:
                check.problems.append(
                    f"session {bot.session_id}: the bot saw {bot.trial_count} trials, "
                    f"the server has {trial_count}"
                )
            if bot.status == "completed" and state["status"] != "completed":
                check.problems.append(
                    f"session {bot.session_id} was completed for the bot but is {state['status']}"
                )
            expected = trial_count if bot.status == "completed" else len(bot.posted)
            if position < expected:
                check.lost += expected - position
                check.problems.append(
                    f"session {bot.session_id}: at trial {position}, the bot stored {expected}"
                )
    return check


def verify_in_database(database_url: str, slug: str, bots: list[BotRecord]) -> Verification:
    """Read the experiment's session and trial rows from the database and ``verify_rows``."""
    from server.core.db import Database
    from server.services.export import session_rows, trial_rows

    ids = {bot.session_id for bot in bots if bot.session_id}
    externals = {bot.external_id for bot in bots}
    database = Database(database_url)
    try:
        with database.reader() as db:
            sessions = [
                row
                for row in session_rows(db, slug)
                if row["session_id"] in ids or row["external_id"] in externals
            ]
            trials = [row for row in trial_rows(db, slug) if row["session_id"] in ids]
    finally:
        database.dispose()
    return verify_rows(bots, sessions, trials, "database")


def verify_through_export(
    base_url: str, slug: str, admin_token: str, bots: list[BotRecord]
) -> Verification:
    """Download the JSON export through the admin endpoint and ``verify_rows`` its tables."""
    try:
        response = httpx.get(
            f"{check_loopback(base_url)}/api/admin/experiments/{slug}/export",
            params={"format": "json"},
            headers={"Authorization": f"Bearer {admin_token}"},
            timeout=300,
        )
    except httpx.TransportError as error:
        return Verification("export", problems=[f"the export request failed: {error}"])
    if response.status_code != 200:
        return Verification(
            "export",
            problems=[f"the export endpoint answered HTTP {response.status_code}: {response.text}"],
        )
    with zipfile.ZipFile(io.BytesIO(response.content)) as archive:
        sessions = json.loads(archive.read("sessions.json"))
        trials = json.loads(archive.read("trials.json"))
    return verify_rows(bots, sessions, trials, "admin export")


# -- servers ------------------------------------------------------------------------------------


def check_loopback(url: str) -> str:
    """``url`` without a trailing slash if its host is loopback; otherwise a SimulationError."""
    parts = urlsplit(url)
    host = parts.hostname
    if parts.scheme not in ("http", "https") or not host:
        raise SimulationError(
            f"the server must be an http:// URL such as http://127.0.0.1:8000, not {url!r}"
        )
    loopback = host.lower() == "localhost"
    if not loopback:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
    if not loopback:
        raise SimulationError(
            f"refusing to simulate against {host}: bots create real sessions, so they only talk "
            "to a server on this machine (127.0.0.0/8, localhost or ::1)"
        )
    return url.rstrip("/")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


@contextmanager
def serving(
    experiment: Path,
    database_url: str,
    timeout_s: float = 60.0,
    clock: ClockKind = "wall",
    admin_token: str | None = None,
) -> Iterator[str]:
    """Run ``remotehri serve`` for ``experiment`` on ``database_url`` on loopback; yield its URL.

    The server is a subprocess on a free port (``clock``: how its live trials tick), in a
    session of its own so that a Ctrl-C stops the bots first; it is stopped when the block
    ends. ``admin_token`` is its ``REMOTEHRI_ADMIN_TOKEN`` (default: the environment's).
    """
    port = _free_port()
    command = [
        sys.executable,
        "-m",
        "server.cli",
        "serve",
        str(experiment.resolve()),
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--database",
        database_url,
        "--log-level",
        "warning",
        "--clock",
        clock,
    ]
    python_path = os.pathsep.join(p for p in (str(REPO_ROOT), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "PYTHONPATH": python_path}
    if admin_token is not None:
        env["REMOTEHRI_ADMIN_TOKEN"] = admin_token
    url = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryFile() as output:
        process = subprocess.Popen(
            command, env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True
        )

        def log() -> str:
            output.seek(0)
            return output.read().decode(errors="replace")[-4000:]

        try:
            deadline = time.monotonic() + timeout_s
            while True:
                if process.poll() is not None:
                    raise SimulationError(
                        f"the server exited with code {process.returncode}:\n{log()}"
                    )
                try:
                    if httpx.get(f"{url}/api/health", timeout=1).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    raise SimulationError(
                        f"the server did not come up in {timeout_s:g} s:\n{log()}"
                    )
                time.sleep(0.1)
            yield url
        finally:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(15)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait(10)


def _backend_name(database_url: str) -> str:
    from sqlalchemy.engine import make_url

    return make_url(database_url).get_backend_name()


def simulate(
    experiment: Path,
    participants: int = 10,
    concurrency: int = 10,
    database: str | None = None,
    server: str | None = None,
    seed: int | None = None,
    *,
    timeout_s: float = 600.0,
    behaviour: BotBehaviour | None = None,
    admin_token: str | None = None,
    verify: bool = True,
    real_time: bool = False,
    progress: TextIO | None = None,
) -> SimulationReport:
    """Run the bots and verify the stored data; return the report.

    With ``server`` the bots use that running (loopback) server, and the data is verified
    through the admin export when ``admin_token`` (default: ``REMOTEHRI_ADMIN_TOKEN``) is set,
    otherwise through the bots' own session states (``verify_through_sessions``); its live
    trials run on its clock. Otherwise a server is started on ``database`` (a temporary SQLite
    file when None), in lock-step unless ``real_time``, so the bots take every live trial in
    trial time, as fast as the server steps it, with an admin token simulate makes for it
    (``admin_token``, default a random one; the environment's is not used): the database is
    read afterwards and the admin export downloaded, and both are verified.
    """
    if database and server:
        raise SimulationError("give either a database or a server, not both")
    if behaviour is not None:
        _checked(behaviour)
    try:
        slug = load_experiment(Path(experiment)).slug
    except ExperimentFileError as error:
        raise SimulationError("\n".join(error.lines())) from error
    seed = secrets.randbits(32) if seed is None else seed
    options: dict[str, Any] = {
        "participants": participants,
        "concurrency": concurrency,
        "seed": seed,
        "timeout_s": timeout_s,
        "behaviour": behaviour,
        "progress": progress,
    }
    if server:
        base_url = check_loopback(server)
        report = asyncio.run(simulate_async(base_url, slug, **options))
        token = admin_token if admin_token is not None else os.environ.get("REMOTEHRI_ADMIN_TOKEN")
        if verify and token:
            report.verification = verify_through_export(base_url, slug, token, report.bots)
        elif verify:
            report.verification = verify_through_sessions(base_url, report.bots)
            report.notes.append(
                "verified through the participant API (each bot's session state): without an "
                "admin token duplicated rows and stored responses cannot be checked; set "
                "REMOTEHRI_ADMIN_TOKEN (the server's) to verify through the admin export"
            )
        return report
    with tempfile.TemporaryDirectory(prefix="remotehri-simulate-") as folder:
        temporary = database is None
        url = database or f"sqlite:///{Path(folder) / 'simulate.sqlite3'}"
        backend = _backend_name(url) + (" (temporary file)" if temporary else "")
        backend += ", wall clock" if real_time else ", lock-step clock"
        own_token = admin_token if admin_token is not None else secrets.token_urlsafe(32)
        with serving(
            Path(experiment),
            url,
            clock="wall" if real_time else "lockstep",
            admin_token=own_token,
        ) as base_url:
            report = asyncio.run(simulate_async(base_url, slug, backend=backend, **options))
            exported = (
                verify_through_export(base_url, slug, own_token, report.bots) if verify else None
            )
        if verify:
            report.verification = _both(verify_in_database(url, slug, report.bots), exported)
    return report


def _both(database: Verification, exported: Verification | None) -> Verification:
    """The database's verification, with the export's discrepancies added (named as such)."""
    if exported is None:
        return database
    database.source = "database and admin export"
    if not exported.ok:
        database.lost = max(database.lost, exported.lost)
        database.duplicated = max(database.duplicated, exported.duplicated)
        database.altered = max(database.altered, exported.altered)
        database.problems += [f"admin export: {problem}" for problem in exported.problems]
        if not exported.problems:
            database.problems.append(
                f"admin export: {exported.lost} lost, {exported.duplicated} duplicated, "
                f"{exported.altered} altered"
            )
    return database


def run_simulation(
    experiment: Path,
    participants: int,
    concurrency: int,
    database: str | None,
    server: str | None,
    seed: int | None,
    distortion: float | None = None,
    real_time: bool = False,
    retry_for_s: float = RetryPolicy.retry_for_s,
) -> int:
    """``remotehri simulate``: run, print the summary and the verification; the exit code.

    0 when every bot completed without surprises and nothing was lost or duplicated, 1 with
    the discrepancies, 2 when the simulation could not run. ``distortion`` is the bots'
    ``BotBehaviour.distortion``; ``retry_for_s`` how long a bot keeps retrying a failing
    request or live connection (``RetryPolicy.retry_for_s``).
    """
    if not (math.isfinite(retry_for_s) and retry_for_s >= 0):
        print(
            f"remotehri simulate: --retry-for must be a number of seconds >= 0, not {retry_for_s}",
            file=sys.stderr,
        )
        return 2
    behaviour = BotBehaviour(distortion=distortion, retry=RetryPolicy(retry_for_s=retry_for_s))
    try:
        report = simulate(
            experiment,
            participants,
            concurrency,
            database,
            server,
            seed,
            behaviour=behaviour,
            real_time=real_time,
            progress=sys.stderr,
        )
    except SimulationError as error:
        print(f"remotehri simulate: {error}", file=sys.stderr)
        return 2
    print(report.summary())
    print()
    for note in report.notes:
        print(note)
    problems = report.problems
    for problem in problems[:50]:
        print(f"problem: {problem}")
    if len(problems) > 50:
        print(f"... and {len(problems) - 50} more problems")
    if report.verification is not None:
        print(report.verification.line())
        for problem in report.verification.problems[:50]:
            print(f"  {problem}")
    return 0 if report.ok else 1
