"""The stored data checked against what the bots were told was stored: database rows, the
admin export, or (without an admin token) each bot's own session state."""

from __future__ import annotations

import io
import json
import zipfile
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any

import httpx

from server.simulate.records import UNSEEN, BotRecord
from server.simulate.servers import check_loopback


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
