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

The package, one module a job: ``answers`` (a trial's response from its type's bot), ``records``
(the bots' behaviour, records and metrics), ``bots`` (the bot loop), ``report``,
``verification``, ``servers`` (the loopback check and the spawned server) and ``runner``
(``simulate`` and the command's entry point).
"""

from __future__ import annotations

from server.simulate.answers import plausible_response
from server.simulate.bots import (
    KEEPALIVE_S,
    MAX_PARTICIPANTS,
    _Bot,
    _BotFailure,
    _Run,
    simulate_async,
)
from server.simulate.records import (
    UNSEEN,
    BotBehaviour,
    BotRecord,
    Metrics,
    SimulationError,
)
from server.simulate.report import (
    ENDPOINTS,
    SimulationReport,
    percentile,
)
from server.simulate.runner import (
    run_simulation,
    simulate,
)
from server.simulate.servers import (
    REPO_ROOT,
    check_loopback,
    serving,
)
from server.simulate.verification import (
    PARTICIPANT_SIDE,
    Verification,
    verify_in_database,
    verify_rows,
    verify_through_export,
    verify_through_sessions,
)

__all__ = [
    "ENDPOINTS",
    "KEEPALIVE_S",
    "MAX_PARTICIPANTS",
    "PARTICIPANT_SIDE",
    "REPO_ROOT",
    "UNSEEN",
    "BotBehaviour",
    "BotRecord",
    "Metrics",
    "SimulationError",
    "SimulationReport",
    "Verification",
    "_Bot",
    "_BotFailure",
    "_Run",
    "check_loopback",
    "percentile",
    "plausible_response",
    "run_simulation",
    "serving",
    "simulate",
    "simulate_async",
    "verify_in_database",
    "verify_rows",
    "verify_through_export",
    "verify_through_sessions",
]
