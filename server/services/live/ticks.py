"""One tick of one live trial: the latest input through the device or key map and the
shared-control pipeline to a command, the world stepped, and what the tick leaves: its step
row (JSON columns encoded once, here) and the snapshot frame the client gets (built from the
same JSON text)."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from server.services.live.protocol import MAX_PENDING_PRESSES, Input, TickReport
from server.services.live.step_rows import EncodedStep, encode_json
from server.services.live.trials import OpenedTrial, TrialFailed, failure_message
from stimuli.interfaces.device_input import Reading, Sample
from stimuli.smoke import nonfinite_path

STALE_INPUT_S = 0.25
STATS_WINDOW = 300  # the last five seconds at 60 Hz


@dataclass
class InputState:
    """The latest input, as the receiver leaves it for the ticks."""

    keys: list[str] = field(default_factory=list)
    #: Presses waiting for ticks, oldest first; at most ``MAX_PENDING_PRESSES``.
    pressed: deque[str] = field(default_factory=lambda: deque(maxlen=MAX_PENDING_PRESSES))
    #: Presses pushed out of ``pressed`` by newer ones since the last ``take_dropped``.
    dropped: int = 0
    seq: int = -1
    received_at: float = 0.0
    hidden: bool = False
    raw: dict[str, Any] = field(default_factory=dict)

    def apply(self, message: Input, now: float) -> None:
        if message.seq <= self.seq:
            return  # out of order or repeated: the newer input already applies
        self.seq = message.seq
        self.keys = list(message.keys)
        downs = [e.key for e in message.events if e.down]
        self.dropped += max(0, len(self.pressed) + len(downs) - MAX_PENDING_PRESSES)
        self.pressed.extend(downs)  # a bounded deque: the oldest presses give way
        self.received_at = now
        self.raw = {
            k: v
            for k, v in (
                ("axes", message.axes),
                ("buttons", message.buttons),
                ("pressure", message.pressure),
            )
            if v is not None
        }

    def take_pressed(self) -> list[str]:
        """The presses of this tick: up to the first repeated key; the rest wait for the next
        ticks, so two quick presses of one key make two moves. At most
        ``MAX_PENDING_PRESSES`` of them, whatever a client sends."""
        taken: list[str] = []
        while self.pressed and self.pressed[0] not in taken:
            taken.append(self.pressed.popleft())
        return taken

    def take_dropped(self) -> int:
        """How many presses a flood pushed out since the last call (0 for a person)."""
        dropped, self.dropped = self.dropped, 0
        return dropped


@dataclass
class TickStats:
    """Tick lateness (from the tick's deadline to its start) and cost (its work: input, world,
    pipeline, encoding and sending), in seconds, of the most recent ticks."""

    lateness: deque[float] = field(default_factory=lambda: deque(maxlen=STATS_WINDOW))
    cost: deque[float] = field(default_factory=lambda: deque(maxlen=STATS_WINDOW))
    ticks: int = 0

    def add(self, lateness: float, cost: float) -> None:
        self.lateness.append(lateness)
        self.cost.append(cost)
        self.ticks += 1

    def report(self) -> TickReport | None:
        if not self.lateness:
            return None

        def ms(values: deque[float], q: float) -> float:
            ordered = sorted(values)
            return 1000.0 * ordered[min(len(ordered) - 1, int(q * len(ordered)))]

        return TickReport(
            ticks=self.ticks,
            lateness_p50_ms=ms(self.lateness, 0.5),
            lateness_p99_ms=ms(self.lateness, 0.99),
            cost_p50_ms=ms(self.cost, 0.5),
            cost_p99_ms=ms(self.cost, 0.99),
        )


def _shown(internals: dict[str, Any]) -> dict[str, Any]:
    """What the participant's screen may show of the assistance: belief, goal, alpha and,
    with an interface layer, what became of the measured action."""
    shown: dict[str, Any] = {
        k: internals[k] for k in ("belief", "inferred_goal", "alpha") if k in internals
    }
    layer = internals.get("interface")
    if layer is not None:
        shown["interface"] = {k: layer[k] for k in ("phi_m", "phi_out", "reason")}
    if "turn" in internals:  # chapter 6: whose turn, and the hand-over countdown
        shown.update(
            {
                k: internals[k]
                for k in ("turn", "countdown_left", "countdown_progress")
                if k in internals
            }
        )
    return shown


@dataclass
class Tick:
    """What one tick left: its step row, the client's frame, and whether the trial ended."""

    row: EncodedStep
    frame: str
    done: bool
    success: bool


class TrialTicker:
    """Ticks one opened trial on the input its connection receives; ``now`` is the clock's
    time (input age counts in trial time on a lock-step clock)."""

    def __init__(self, trial: OpenedTrial, input_state: InputState, now: Callable[[], float]):
        self.trial = trial
        self.input = input_state
        self.now = now
        self.period = 1.0 / trial.tick_hz

    def tick(self) -> Tick:
        """Run the trial's next tick; ``TrialFailed`` if its world or pipeline raises or its
        tick is not finite JSON."""
        try:
            return self._tick()
        except Exception as error:  # the world's or the pipeline's: the trial fails
            message = failure_message(f"tick {self.trial.tick + 1} failed", error)
            raise TrialFailed(message) from error

    def _read_device(self, held: list[str], pressed: list[str], stale: bool) -> Reading | None:
        """The trial's input device on this tick's samples (None without one); read before
        the assistance, whose interface layer takes the measured action from it."""
        trial = self.trial
        if trial.device is None:
            return None
        raw = self.input.raw
        sample = Sample(
            held=held,
            pressed=pressed,
            axes=raw.get("axes"),
            buttons=raw.get("buttons"),
            pressure=raw.get("pressure"),
            stale=stale,
        )
        return trial.device.read(sample, trial.world.control_mode())

    def _tick(self) -> Tick:
        trial, state, period = self.trial, self.input, self.period
        stale = state.hidden or self.now() - state.received_at > STALE_INPUT_S
        held = [] if stale else state.keys
        pressed = state.take_pressed()
        dropped = state.take_dropped()
        if state.hidden:
            pressed = []
        reading = self._read_device(held, pressed, stale)
        command = trial.keymap.command(held, pressed) if reading is None else reading.command
        internals = None
        if trial.assist is not None:
            pressure = state.raw.get("pressure")
            assisted = trial.assist.step(
                command,
                period,
                held=held,
                pressed=pressed,
                pressure=None if stale or reading is not None else pressure,
            )
            command, internals = assisted.command, assisted.internals
        result = trial.world.step(command, period)
        if not result.done and trial.world.time >= trial.time_limit_s:
            trial.timed_out = True
            result.done, result.success = True, False
            result.events.append({"kind": "timeout", "time_limit_s": trial.time_limit_s})
        snapshot = trial.world.snapshot()
        mode = snapshot.get("mode")
        logged_input = {
            "keys": held,
            "pressed": pressed,
            **({"dropped_presses": dropped} if dropped else {}),
            "seq": state.seq,
            "stale": stale,
            **state.raw,
            **({} if reading is None else reading.log),
        }
        t = trial.world.time
        command_json = command.to_json()
        try:
            snapshot_text = encode_json(snapshot)
            events_text = encode_json(result.events) if result.events else "[]"
            internals_text = "null" if internals is None else encode_json(internals)
            shown = "" if internals is None else ',"assistance":' + encode_json(_shown(internals))
            row = EncodedStep(
                session_pk=trial.session_pk,
                trial_index=trial.trial_index,
                tick=trial.tick + 1,
                t=float(t),
                snapshot=snapshot_text,
                input=encode_json(logged_input),
                command=encode_json(command_json),
                mode=None if mode is None else str(mode),
                events=events_text,
                assistance=internals_text,
                attempt=trial.attempt,
            )
            time_text = encode_json(row.t)
        except ValueError:
            parts = {
                "snapshot": snapshot,
                "events": result.events,
                "assistance": internals,
                "command": command_json,
                "input": logged_input,
                "time": t,
            }
            raise ValueError(_nonfinite(parts)) from None
        trial.tick, trial.t = row.tick, row.t
        # protocol.Snapshot's shape, from the row's text: building the model (or encoding the
        # snapshot again) for every frame would cost more than stepping most worlds.
        frame = (
            f'{{"v":1,"type":"snapshot","tick":{row.tick},"t":{time_text},'
            f'"ack":{state.seq},"snapshot":{snapshot_text},"events":{events_text}{shown}}}'
        )
        return Tick(row, frame, result.done, result.success)


def _nonfinite(parts: dict[str, Any]) -> str:
    """Which of a tick's ``parts`` holds a NaN or infinity, and where."""
    for what, value in parts.items():
        path = nonfinite_path(value, what)
        if path is not None:
            return f"the {what} holds a NaN or infinity at {path}"
    return "the tick is not finite JSON"
