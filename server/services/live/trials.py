"""The database side of a live trial: open (authenticate, build or resume the world) and
finish (last steps and the result in one transaction), or fail: a world or pipeline that
raises or goes non-finite ends its trial with a failed result, so the session moves on
(``docs/live-protocol.md``, "A trial that fails"). The steps in between go through the
process's one ``StepWriter``, which also runs ``finish`` and ``fail``, after the trial's
earlier steps."""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.orm import Session

from server.core.experiment_file import Experiment
from server.core.settings import ClockKind
from server.persistence.models import LiveRun, ParticipantSession, SessionEvent, TrialStep
from server.services.device_settings import session_input_spec
from server.services.errors import FlowError
from server.services.live import assistance
from server.services.live.clock import Metronome
from server.services.live.protocol import FailedTrial
from server.services.live.step_rows import EncodedStep, insert_steps
from server.services.live.step_writer import StepWriter
from server.services.participants import ParticipantFlow
from server.services.views import ResultSubmission, SessionState
from stimuli.interfaces.device_input import DeviceReader, SwitchInput
from stimuli.interfaces.keyboard import KeyMap
from stimuli.registry import REGISTRY
from stimuli.shared_control.pipeline import Assistant
from stimuli.smoke import check_finite
from stimuli.specs.base import TrialSpec
from stimuli.specs.limits import DEFAULT_TICK_HZ, DEFAULT_TIME_LIMIT_S, tick_rate, time_limit
from stimuli.worlds.base import World, offered_actions

__all__ = [
    "DEFAULT_TICK_HZ",
    "DEFAULT_TIME_LIMIT_S",
    "LiveTrials",
    "OpenedTrial",
    "Replaced",
    "TrialFailed",
    "offered_actions",
]

#: The code of the ``error`` message, and of the stored result's ``error``, of a failed trial.
FAILURE_CODE = "trial_failed"
#: The session event that records a failed trial.
FAILURE_EVENT = "live_trial_failed"
_MAX_MESSAGE = 500

logger = logging.getLogger(__name__)


class Replaced(Exception):
    """A newer connection took this live trial over."""


class TrialFailed(Exception):
    """The trial's world or pipeline raised or went non-finite; ``message`` says what (and is
    what the participant is told: the trial is stored as failed and the session moves on);
    ``trial`` names the trial when it is known where the failure is raised."""

    def __init__(self, message: str, trial: FailedTrial | None = None) -> None:
        self.message = message
        self.trial = trial
        super().__init__(message)


_LINE_BREAKS = re.compile(r"\s*[\r\n\u2028\u2029]+\s*")


def log_failure(
    session_id: str,
    trial: FailedTrial,
    code: str,
    message: str,
    error: BaseException | None,
) -> None:
    """Log a live trial that ended with 1011, with the session and the trial as ``key=value``
    fields (the same fields are in the record's ``extra``) and the traceback of ``error``."""
    logger.error(
        "live trial ended: session=%s trial_index=%d trial_id=%s stimulus_type=%s code=%s: %s",
        session_id,
        trial.index,
        trial.id,
        trial.stimulus_type,
        code,
        message,
        exc_info=error,
        extra={
            "session_id": session_id,
            "trial_index": trial.index,
            "trial_id": trial.id,
            "stimulus_type": trial.stimulus_type,
            "code": code,
        },
    )


def failure_message(what: str, error: BaseException) -> str:
    """A one-line account of ``error`` while doing ``what``, safe to store and send (no NUL,
    no lone surrogate, no line break, at most ``_MAX_MESSAGE`` characters): the exception's
    type and text, never its traceback (the server's log has that)."""
    said = (
        str(error)
        if isinstance(error, ValueError | TrialFailed)
        else (f"{type(error).__name__}: {error}")
    )
    text = f"{what}: {said}" if said else what
    text = _LINE_BREAKS.sub(" ", text.replace("\x00", "")).strip()
    clean = text.encode("utf-8", "replace").decode("utf-8")
    return clean if len(clean) <= _MAX_MESSAGE else clean[: _MAX_MESSAGE - 3] + "..."


@dataclass
class OpenedTrial:
    """A live trial ready to run: its world (reset or restored), key map (or input device)
    and ownership."""

    session_pk: int
    session_id: str
    token: str
    trial_index: int
    trial_id: str
    spec: TrialSpec
    world: World
    keymap: KeyMap
    generation: int
    tick: int
    resumed: bool
    tick_hz: float
    time_limit_s: float
    assist: Assistant | None = None
    device: DeviceReader | None = None
    timed_out: bool = False
    #: Trial time of the last tick run (or of the step it resumed from).
    t: float = 0.0
    #: The session's attempt at the trial: 1, one more for every resume of the session at it
    #: (``TrialStep.attempt`` of every step this run logs).
    attempt: int = 1

    def named(self) -> FailedTrial:
        """The trial, as an ``error`` that ends it names it."""
        return FailedTrial(
            index=self.trial_index, id=self.trial_id, stimulus_type=self.spec.stimulusType
        )


def input_device(spec: TrialSpec, world: World, assist: Assistant | None) -> DeviceReader | None:
    """The reader of the trial's ``input`` device (None: the key map drives the world), fed to
    chapter 4's layer when the trial has one."""
    device_spec = spec.input_part()
    if device_spec is None:
        return None
    scene = world.scene()
    reader = device_spec.reader(
        world.control_axes, [mode["axes"] for mode in scene["modes"]], scene["mode_switching"]
    )
    # Blending shared control and turn taking both keep their interface layer as ``interface``.
    layer = assist.interface if assist is not None else None
    if layer is not None and isinstance(reader, SwitchInput):
        layer.attach(reader)
    return reader


def trial_seed(session_seed: int, trial_index: int) -> int:
    """The world's seed: fixed per (session, trial), so a resumed trial keeps its randomness."""
    return (session_seed * 1_000_003 + trial_index * 7_919) % (2**63)


class LiveTrials:
    """Opening and finishing live trials over the participant flow's database, with the
    process's clock for wall-clock trials and its one step writer."""

    def __init__(self, flow: ParticipantFlow, clock: ClockKind = "wall") -> None:
        self.flow = flow
        self.database = flow.database
        self.clock = clock
        self.metronome = Metronome()
        self.writer = StepWriter(self.database)

    def open(self, session_id: str, token: str, trial_index: int) -> OpenedTrial:
        """Authenticate, check that ``trial_index`` is the session's current live trial, take
        ownership (bumping the generation) and build the world, resumed from its last step.

        A world, key map, input device or pipeline that cannot be built or restored (or
        whose state is not finite) raises ``TrialFailed`` after the trial was stored as
        failed, so the session moves on instead of failing the same way on every reconnect.
        """
        failure: str | None = None
        cause: Exception | None = None
        named: FailedTrial | None = None
        with self.database.transaction() as db:
            session = self.flow.authenticate(db, session_id, token, lock=True)
            if session.status != "active" or session.current_index != trial_index:
                raise FlowError(
                    409,
                    "not_current",
                    f"trial {trial_index} is not the current trial of this session "
                    f"(current: {session.current_index}, status: {session.status})",
                )
            experiment = self.flow.catalog.version(db, session.experiment_version)
            trial_id = session.trial_order[trial_index]["trial_id"]
            definition = experiment.trials[trial_id]
            entry = REGISTRY[definition.trial_type]
            if entry.world is None:
                raise FlowError(
                    409, "not_live", f"a {definition.trial_type} trial is not a live trial"
                )
            run = db.get(LiveRun, (session.pk, trial_index), with_for_update=True)
            if run is None:
                run = LiveRun(
                    session_pk=session.pk,
                    trial_index=trial_index,
                    generation=0,
                    seed=trial_seed(session.seed, trial_index),
                )
                db.add(run)
            run.generation += 1
            last = self._last_step(db, session, trial_index)
            try:
                built = self._build(
                    db, session, experiment, trial_index, definition.spec, run, last
                )
            except (SQLAlchemyError, FlowError):
                raise  # the database's or the flow's: nothing wrong with the trial
            except Exception as error:  # the trial's own code: its world or pipeline
                failure = failure_message("the trial could not start", error)
                cause = error
                named = FailedTrial(
                    index=trial_index, id=trial_id, stimulus_type=definition.trial_type
                )
                self._store_failure(
                    db,
                    session,
                    trial_index,
                    trial_id,
                    failure,
                    tick=last.tick if last is not None else 0,
                    t=last.t if last is not None else 0.0,
                )
            else:
                world, keymap, assist, device = built
                return OpenedTrial(
                    session_pk=session.pk,
                    session_id=session.id,
                    token=token,
                    trial_index=trial_index,
                    trial_id=trial_id,
                    spec=definition.spec,
                    world=world,
                    keymap=keymap,
                    generation=run.generation,
                    tick=last.tick if last else 0,
                    t=last.t if last else 0.0,
                    resumed=last is not None,
                    attempt=self._attempt(db, session.pk, trial_index),
                    tick_hz=tick_rate(definition.spec),
                    time_limit_s=time_limit(definition.spec),
                    assist=assist,
                    device=device,
                )
        assert failure is not None and named is not None  # the transaction returned otherwise
        log_failure(session_id, named, FAILURE_CODE, failure, cause)
        raise TrialFailed(failure, named) from cause

    @staticmethod
    def _build(
        db: Session,
        session: ParticipantSession,
        experiment: Experiment,
        trial_index: int,
        spec: TrialSpec,
        run: LiveRun,
        last: TrialStep | None,
    ) -> tuple[World, KeyMap, Assistant | None, DeviceReader | None]:
        """The trial's world (reset, then restored from ``last``), key map, shared control and
        input device; raises whatever they raise."""
        factory = REGISTRY[spec.stimulusType].world
        assert factory is not None
        world = factory(spec)
        world.reset(seed=run.seed)
        if last is not None:
            world.restore(last.snapshot)
        check_finite(world.snapshot(), "the world's snapshot")
        check_finite(world.scene(), "the world's scene")
        keymap = KeyMap.for_world(world.control_axes, offered_actions(world), spec.key_map())
        assist = assistance.build(
            db,
            session,
            experiment,
            trial_index,
            spec,
            world,
            last.assistance if last is not None else None,
        )
        # The reader takes the session's device-check settings, as the served spec does;
        # the world comes from the file's spec.
        adjusted = session_input_spec(db, session, experiment, trial_index, spec)
        device = input_device(adjusted, world, assist)
        return world, keymap, assist, device

    @staticmethod
    def _last_step(db: Session, session: ParticipantSession, trial_index: int) -> TrialStep | None:
        return db.scalars(
            select(TrialStep)
            .where(TrialStep.session_pk == session.pk, TrialStep.trial_index == trial_index)
            .order_by(TrialStep.tick.desc())
            .limit(1)
        ).first()

    @staticmethod
    def _attempt(db: Session, session_pk: int, trial_index: int) -> int:
        """1 plus the session's resumes at the trial (``session_rows.trial_attempt``)."""
        resumes = db.scalar(
            select(func.count())
            .select_from(SessionEvent)
            .where(
                SessionEvent.session_pk == session_pk,
                SessionEvent.trial_index == trial_index,
                SessionEvent.kind == "resumed",
            )
        )
        return 1 + int(resumes or 0)

    def _own(self, db: Session, trial: OpenedTrial) -> None:
        run = db.get(
            LiveRun,
            (trial.session_pk, trial.trial_index),
            with_for_update=True,
            populate_existing=True,
        )
        if run is None or run.generation != trial.generation:
            raise Replaced()

    @staticmethod
    def _add_steps(db: Session, steps: list[EncodedStep]) -> None:
        insert_steps(db.connection(), steps)

    def finish(
        self, trial: OpenedTrial, steps: list[EncodedStep], summary: dict[str, Any]
    ) -> SessionState:
        """Store the last steps and the trial's result together; return the next state."""
        with self.database.transaction() as db:
            self._own(db, trial)
            self._add_steps(db, steps)
            session = self.flow.authenticate(db, trial.session_id, trial.token, lock=True)
            time_s = summary.get("time_s")
            submission = ResultSubmission(
                trial_index=trial.trial_index,
                trial_id=trial.trial_id,
                response=summary,
                rt_ms=float(time_s) * 1000.0 if isinstance(time_s, int | float) else None,
                client={"live": True, "ticks": trial.tick},
            )
            self.flow.store(db, session, submission, validate=False)
            db.flush()
            return self.flow.describe(db, session)

    def fail(self, trial: OpenedTrial, steps: list[EncodedStep], message: str) -> SessionState:
        """Store the steps so far and the trial as failed with ``message`` (a result with
        ``success`` false, ``failed`` true and the error, and a ``live_trial_failed`` session
        event), in one transaction; return the next state. ``Replaced`` if another connection
        owns the trial now (it will meet the failure itself)."""
        with self.database.transaction() as db:
            self._own(db, trial)
            self._add_steps(db, steps)
            session = self.flow.authenticate(db, trial.session_id, trial.token, lock=True)
            self._store_failure(
                db, session, trial.trial_index, trial.trial_id, message, trial.tick, trial.t
            )
            db.flush()
            return self.flow.describe(db, session)

    def _store_failure(
        self,
        db: Session,
        session: ParticipantSession,
        trial_index: int,
        trial_id: str,
        message: str,
        tick: int,
        t: float,
    ) -> None:
        """The failed result of a live trial and its session event, inside ``db``'s
        transaction (the session moves on to the next trial)."""
        error = {"code": FAILURE_CODE, "message": message}
        response = {
            "success": False,
            "failed": True,
            "error": error,
            "time_s": t,
            "ticks": tick,
        }
        submission = ResultSubmission(
            trial_index=trial_index,
            trial_id=trial_id,
            response=response,
            rt_ms=None,
            client={"live": True, "ticks": tick, "failed": True},
        )
        if session.status == "active" and session.current_index == trial_index:
            db.add(
                SessionEvent(
                    session_pk=session.pk,
                    trial_index=trial_index,
                    kind=FAILURE_EVENT,
                    payload={"trial_id": trial_id, "tick": tick, "t": t, **error},
                )
            )
        self.flow.store(db, session, submission, validate=False)
