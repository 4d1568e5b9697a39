"""Per-address rate limits: token buckets in memory, for a bounded number of addresses.

A bucket holds up to ``burst`` tokens and refills at ``per_minute`` tokens a minute; an action
takes one token, and without one it is refused with how long until the next token. Buckets
live in this process only: each of ``remotehri serve --workers N``'s processes keeps its own,
holding its share of every limit (``Rate.share``), so that together they allow no more than
the settings say. At most ``max_addresses`` are kept (per process): the least recently seen
address is forgotten first, which only ever gives that address a fresh, full bucket.
"""

from __future__ import annotations

import ipaddress
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

from server.core.settings import Settings
from server.services.errors import FlowError

#: IPv6 hosts are limited per /64: one subscriber usually holds a whole /64.
IPV6_PREFIX = 64


class RateLimited(FlowError):
    """A 429: too many of one action from one address; ``retry_after_s`` until it may retry."""

    def __init__(self, what: str, retry_after_s: float) -> None:
        self.retry_after_s = max(1, math.ceil(retry_after_s))
        super().__init__(
            429,
            "rate_limited",
            f"too many {what} from your address: retry in {self.retry_after_s} s",
        )


@dataclass(frozen=True)
class Rate:
    """``burst`` actions at once, then ``per_minute`` a minute."""

    per_minute: float
    burst: int

    def share(self, processes: int) -> Rate:
        """What one of ``processes`` server processes allows, so that all of them together
        allow at most this rate and burst (a burst of at least one each, so none refuses
        everything). The kernel spreads an address's new connections evenly over the
        processes (``server/workers.py``), so its share is about what reaches each."""
        return Rate(self.per_minute / processes, max(1, self.burst // processes))


def address_key(host: str) -> str:
    """The key an address is counted under: an IPv4 address itself, an IPv6 address's /64
    network (an IPv4-mapped one as IPv4), anything else (a Unix socket, a test client) as is."""
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        return host
    if isinstance(address, ipaddress.IPv6Address):
        if address.ipv4_mapped is not None:
            return str(address.ipv4_mapped)
        return str(ipaddress.IPv6Network((address, IPV6_PREFIX), strict=False))
    return str(address)


class AddressLimiter:
    """Token buckets by address (thread-safe: admin checks run in the thread pool)."""

    def __init__(
        self,
        rate: Rate,
        max_addresses: int,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.rate = rate
        self.max_addresses = max_addresses
        self._clock = clock
        self._refill_per_s = rate.per_minute / 60.0
        #: address key -> (tokens, when they were counted), least recently seen first.
        self._buckets: OrderedDict[str, tuple[float, float]] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._buckets)

    def _tokens(self, key: str, now: float) -> float:
        tokens, at = self._buckets.get(key, (float(self.rate.burst), now))
        return min(float(self.rate.burst), tokens + (now - at) * self._refill_per_s)

    def _store(self, key: str, tokens: float, now: float) -> None:
        self._buckets[key] = (tokens, now)
        self._buckets.move_to_end(key)
        while len(self._buckets) > self.max_addresses:
            self._buckets.popitem(last=False)

    def wait(self, host: str) -> float:
        """Seconds until ``host`` may act again (0 when it may now); takes nothing."""
        key = address_key(host)
        with self._lock:
            tokens = self._tokens(key, self._clock())
        return 0.0 if tokens >= 1.0 else (1.0 - tokens) / self._refill_per_s

    def take(self, host: str) -> float:
        """Take a token for ``host``: 0 when it had one, else the seconds until it will."""
        key = address_key(host)
        with self._lock:
            now = self._clock()
            tokens = self._tokens(key, now)
            if tokens < 1.0:
                self._store(key, tokens, now)
                return (1.0 - tokens) / self._refill_per_s
            self._store(key, tokens - 1.0, now)
            return 0.0


@dataclass
class Limits:
    """The server's rate limits: session starts and wrong admin tokens, per address."""

    session_starts: AddressLimiter
    admin_failures: AddressLimiter

    @classmethod
    def from_settings(cls, settings: Settings) -> Limits:
        """This process's limits: its share of the settings' among ``settings.workers``."""
        addresses = settings.rate_limit_addresses
        starts = Rate(settings.session_starts_per_minute, settings.session_start_burst)
        failures = Rate(settings.admin_failures_per_minute, settings.admin_failure_burst)
        return cls(
            session_starts=AddressLimiter(starts.share(settings.workers), addresses),
            admin_failures=AddressLimiter(failures.share(settings.workers), addresses),
        )
