"""How bots ride out a server that is away for a while (a restart, a proxy answering 503, a
rate limit): exponential backoff with jitter, per attempt capped, for a total time.

An operation (one HTTP request, one live trial's connection) that fails is tried again after
``RetryPolicy.delay``: ``first_s`` doubling up to ``cap_s``, each pause drawn from the upper
half of its step so that bots which failed together do not knock together again. It gives up
once it has been failing for ``retry_for_s``. A ``Retry-After`` the server sends is honoured:
the pause is at least that long, and a bot gives up at once rather than come back earlier than
asked when the wait would outlast its budget.
"""

from __future__ import annotations

import asyncio
import math
import random
import time
from collections import Counter
from dataclasses import dataclass, field
from datetime import UTC, datetime
from email.utils import parsedate_to_datetime

#: HTTP answers that say "come back later" rather than "this request is wrong": retried, and
#: not counted as unexpected errors when a retry then succeeds.
TRANSIENT_STATUSES = frozenset({429, 502, 503, 504})
#: Websocket close codes of a connection lost or shut down with the server (1006: no close
#: frame at all, as after a SIGKILL), not a verdict on the trial: a reconnect resumes it.
DROPPED_CLOSE_CODES = frozenset({1001, 1006, 1012, 1013, 1014})


class GaveUp(Exception):
    """An operation kept failing for the whole retry budget."""


@dataclass(frozen=True)
class RetryPolicy:
    """How long and how often a bot tries again: pauses from ``first_s`` doubling to ``cap_s``
    (seconds), for at most ``retry_for_s`` seconds of failing (0: never retry)."""

    retry_for_s: float = 30.0
    first_s: float = 0.1
    cap_s: float = 2.0

    def problems(self) -> list[str]:
        """What is wrong with the policy's numbers, each naming its field; empty when usable."""
        found = []
        for name in ("retry_for_s", "first_s", "cap_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                found.append(f"{name} must be a finite number of seconds >= 0, not {value}")
        if not found and self.cap_s < self.first_s:
            found.append(f"cap_s ({self.cap_s}) must be at least first_s ({self.first_s})")
        return found

    def delay(self, attempt: int, rng: random.Random) -> float:
        """The pause before retry ``attempt`` (0 for the first): step = min(cap_s, first_s *
        2**attempt), drawn uniformly from [step / 2, step] ("equal jitter")."""
        step = min(self.cap_s, self.first_s * 2.0 ** min(attempt, 64))
        return rng.uniform(step / 2.0, step)


@dataclass
class RetryTally:
    """What riding out errors cost a run: retries by reason, the pauses' total (summed over the
    bots), the longest time one operation kept failing before it went through or gave up, and
    the live trials' reconnects with the ticks they had to drive again (stepped before a crash,
    not yet stored, so the resumed trial restarts from the last stored tick)."""

    retries: int = 0
    waited_s: float = 0.0
    longest_s: float = 0.0
    reasons: Counter[str] = field(default_factory=Counter)
    reconnects: int = 0
    ticks_redone: int = 0

    def line(self) -> str:
        """``12 retries (ConnectError: 8, HTTP 503: 4), 3.2 s waiting in all, longest 1.9 s;
        2 live reconnects, 41 ticks driven again``, or ``none``."""
        if not self.retries and not self.reconnects:
            return "none"
        why = ", ".join(f"{k}: {n}" for k, n in sorted(self.reasons.items()))
        text = (
            f"{self.retries} retries ({why}), {self.waited_s:.1f} s waiting in all, "
            f"longest {self.longest_s:.1f} s"
        )
        if self.reconnects:
            text += f"; {self.reconnects} live reconnects, {self.ticks_redone} ticks driven again"
        return text


def retry_after_s(value: str | None, now: datetime | None = None) -> float | None:
    """The wait a ``Retry-After`` header asks for, in seconds (delta-seconds or an HTTP date,
    RFC 9110 10.2.3); None when there is none or it cannot be read."""
    if value is None or not value.strip():
        return None
    text = value.strip()
    if text.isdigit():
        return float(text)
    try:
        when = parsedate_to_datetime(text)
    except (TypeError, ValueError, IndexError):
        return None
    if when.tzinfo is None:
        when = when.replace(tzinfo=UTC)
    return max(0.0, (when - (now or datetime.now(UTC))).total_seconds())


class Backoff:
    """The retries of one operation: ``pause`` before each new attempt, until the operation
    has been failing for ``policy.retry_for_s`` (then ``GaveUp``); counted in ``tally``."""

    def __init__(
        self,
        policy: RetryPolicy,
        tally: RetryTally,
        what: str,
        rng: random.Random | None = None,
    ) -> None:
        self.policy = policy
        self.tally = tally
        self.what = what
        # Not the bot's answer source: a bot's answers stay the same whether or not it had to
        # retry, so a seed reproduces them.
        self.rng = rng or random.Random()
        self.attempts = 0
        self._failing_since: float | None = None

    @property
    def retried(self) -> bool:
        """Whether the operation needed more than one attempt."""
        return self.attempts > 0

    def succeeded(self) -> None:
        """The operation made progress: a later failure starts a fresh budget."""
        self._failing_since = None
        self.attempts = 0

    async def pause(
        self, reason: str, retry_after: float | None = None, detail: str | None = None
    ) -> None:
        """Wait before the next attempt after a failure for ``reason`` (a short key such as
        ``HTTP 503``; ``detail`` says more), at least ``retry_after`` seconds when the server
        asked for it; ``GaveUp`` when the budget is spent or the server's wait outlasts it."""
        now = time.monotonic()
        if self._failing_since is None:
            self._failing_since = now
        failing = now - self._failing_since
        left = self.policy.retry_for_s - failing
        if left <= 0 or (retry_after is not None and retry_after > left):
            asked = "" if retry_after is None else f", the server asks to wait {retry_after:g} s"
            raise GaveUp(
                f"{self.what}: still failing after {failing:.1f} s and "
                f"{self.attempts + 1} attempts (retrying for at most "
                f"{self.policy.retry_for_s:g} s{asked}); last: {detail or reason}"
            )
        delay = min(left, max(self.policy.delay(self.attempts, self.rng), retry_after or 0.0))
        self.tally.retries += 1
        self.tally.reasons[reason] += 1
        began = time.monotonic()
        await asyncio.sleep(delay)
        self.attempts += 1
        after = time.monotonic()
        self.tally.waited_s += after - began
        self.tally.longest_s = max(self.tally.longest_s, after - self._failing_since)
