"""The live line of ``remotehri simulate``: how many bots are done and where the others are.

On a terminal the line is rewritten in place every second; into a file or a pipe (CI logs) a
line is printed every ``LOG_EVERY_S`` seconds instead.
"""

from __future__ import annotations

import asyncio
import sys
import time
from collections import Counter
from collections.abc import Sequence
from typing import Protocol, TextIO

LOG_EVERY_S = 10.0


class BotProgress(Protocol):
    status: str
    trial_count: int | None
    live_trials: int

    @property
    def position(self) -> int | None: ...


def progress_line(bots: Sequence[BotProgress], elapsed_s: float) -> str:
    """``12.3 s  3/5 done (3 completed)  2 running: trials 14/40, 9/40  7 live trials``."""
    statuses = Counter(bot.status for bot in bots)
    finished = {s: n for s, n in statuses.items() if s not in ("waiting", "active")}
    done = sum(finished.values())
    parts = [f"{elapsed_s:6.1f} s", f"{done}/{len(bots)} done"]
    if finished:
        parts[-1] += " (" + ", ".join(f"{n} {s}" for s, n in sorted(finished.items())) + ")"
    running = [bot for bot in bots if bot.status == "active"]
    if running:
        where = ", ".join(
            f"{bot.position if bot.position is not None else 0}/{bot.trial_count or '?'}"
            for bot in running[:6]
        )
        more = f" +{len(running) - 6}" if len(running) > 6 else ""
        parts.append(f"{len(running)} running: trials {where}{more}")
    parts.append(f"{sum(bot.live_trials for bot in bots)} live trials")
    return "  ".join(parts)


async def show_progress(
    bots: Sequence[BotProgress], began: float, stream: TextIO | None = None
) -> None:
    """Print ``progress_line`` until cancelled (then end the rewritten line)."""
    out = stream or sys.stderr
    tty = out.isatty()
    last_logged = time.perf_counter()
    try:
        while True:
            await asyncio.sleep(1.0)
            now = time.perf_counter()
            if tty:
                out.write("\r\x1b[2K" + progress_line(bots, now - began))
                out.flush()
            elif now - last_logged >= LOG_EVERY_S:
                last_logged = now
                print(progress_line(bots, now - began), file=out, flush=True)
    finally:
        if tty:
            out.write("\r\x1b[2K")
            out.flush()
