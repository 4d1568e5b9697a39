"""Run the Node load generator (``participants.mjs``) once and read its JSON report."""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

GENERATOR = Path(__file__).resolve().with_name("participants.mjs")


class GeneratorFailed(Exception):
    """The generator could not run (bad config, node missing); not a server's failure."""


@dataclass(frozen=True)
class Latency:
    """Percentiles of one set of latencies, in milliseconds (None: no sample)."""

    count: int
    p50: float | None
    p90: float | None
    p99: float | None
    max: float | None

    @staticmethod
    def of(summary: dict[str, Any]) -> Latency:
        """The percentiles of one ``summary`` object of the report."""
        return Latency(
            int(summary["count"]), summary["p50"], summary["p90"], summary["p99"], summary["max"]
        )

    def triple(self) -> str:
        """``p50/p90/p99`` rounded to whole milliseconds (under 10 ms: one decimal)."""
        return "/".join(_ms(v) for v in (self.p50, self.p90, self.p99))

    def pair(self) -> str:
        """``p50/p99``, rounded as in ``triple``."""
        return f"{_ms(self.p50)}/{_ms(self.p99)}"


def _ms(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:.1f}" if value < 10 else f"{value:.0f}"


@dataclass(frozen=True)
class LoadReport:
    """What the generator measured in one lane (see participants.mjs for the fields)."""

    raw: dict[str, Any]

    @property
    def requests_per_s(self) -> float:
        return float(self.raw["requests_per_s"])

    @property
    def requests_total(self) -> int:
        """Every request that completed, the warm-up included."""
        return int(self.raw["requests_total"])

    @property
    def overall(self) -> Latency:
        return Latency.of(self.raw["overall"])

    @property
    def connect(self) -> Latency:
        """TCP connect time of the participants' new connections (not a request)."""
        return Latency.of(self.raw["connect"])

    def endpoint(self, name: str) -> Latency | None:
        """Latency of one endpoint, None when the lane never called it."""
        summary = self.raw["endpoints"].get(name)
        return None if summary is None else Latency.of(summary)

    @property
    def participants(self) -> dict[str, int]:
        return {k: int(v) for k, v in self.raw["participants"].items()}

    @property
    def sessions(self) -> list[dict[str, Any]]:
        """Native flow: ``{id, finished, answered}`` of every participant that got a session."""
        return list(self.raw["sessions"])

    @property
    def errors(self) -> dict[str, int]:
        """``"endpoint status"`` -> count of the failed requests (any non-2xx or transport error)."""
        return {k: int(v) for k, v in self.raw["errors"].items()}

    @property
    def failures(self) -> list[str]:
        return list(self.raw["failures"])

    @property
    def cpu_percent(self) -> float:
        """The generator's own CPU use in the measured window, in % of one core."""
        return float(self.raw["generator_cpu"]["percent_of_core"])


def run_generator(config: dict[str, Any], timeout_s: float = 600.0) -> LoadReport:
    """Run ``participants.mjs`` with ``config`` (passed on stdin) and return its report."""
    try:
        done = subprocess.run(
            ["node", str(GENERATOR)],
            input=json.dumps(config),
            capture_output=True,
            text=True,
            timeout=timeout_s,
            env={**os.environ, "NODE_OPTIONS": ""},
            check=False,
        )
    except FileNotFoundError:
        raise GeneratorFailed("node is not installed (Node 20 runs the load generator)") from None
    if done.returncode != 0:
        raise GeneratorFailed(f"participants.mjs exited {done.returncode}: {done.stderr.strip()}")
    try:
        return LoadReport(json.loads(done.stdout))
    except json.JSONDecodeError as error:
        raise GeneratorFailed(f"participants.mjs printed no JSON report: {error}") from None
