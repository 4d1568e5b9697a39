"""The outcome of a simulation: counts, latency percentiles, problems and the summary table."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from server.simulate.records import BotRecord, Metrics
from server.simulate.verification import Verification

ENDPOINTS = ("experiment", "start", "resume", "state", "result")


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
