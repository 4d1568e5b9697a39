"""The bot loop: each bot starts a session and answers (or drives) trial after trial."""

from __future__ import annotations

import asyncio
import math
import random
import secrets
import ssl
import time
from typing import Any, TextIO

import httpx

from server.bot_retry import (
    TRANSIENT_STATUSES,
    Backoff,
    GaveUp,
    retry_after_s,
)
from server.live_bots import can_drive, drive_live_trial
from server.simulate.answers import plausible_response
from server.simulate.records import UNSEEN, BotBehaviour, BotRecord, Metrics, SimulationError
from server.simulate.report import SimulationReport
from server.simulate.servers import check_loopback
from server.simulate_progress import show_progress

MAX_PARTICIPANTS = 100_000
#: How long a bot keeps an idle connection: less than the server's keep-alive timeout (5 s).
KEEPALIVE_S = 2.0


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
