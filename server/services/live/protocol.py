"""The websocket protocol of live trials, version 1: typed messages in both directions.

Client messages are validated as a discriminated union on ``type``; anything else gets an
``error`` message that says what was expected, and the loop goes on.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from server.core.settings import ClockKind
from stimuli.specs.input_device import MAX_AXES, MAX_BUTTONS, MAX_KEY_LENGTH

PROTOCOL_VERSION = 1
MAX_MESSAGE_BYTES = 64 * 1024
MAX_KEYS = 32
#: Key transitions one ``input`` message may carry.
MAX_EVENTS = 64
#: Key presses that may wait for ticks (a tick takes presses up to the first repeated key).
#: A person presses a few keys per second and every tick takes at least one, so only a flood
#: fills it; beyond it the oldest presses are dropped (the step log counts them), which keeps
#: the newest intent and bounds the work of a tick and the delay of a press alike.
MAX_PENDING_PRESSES = 32
#: The most ticks one ``step`` message grants (10 s at 60 Hz).
MAX_STEP_TICKS = 600

KeyName = Annotated[str, Field(min_length=1, max_length=MAX_KEY_LENGTH)]


class _Message(BaseModel):
    # NaN and infinities are no input a device produces, and no backend stores them in JSON.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    v: Literal[1] = 1


class Hello(_Message):
    """First message of a connection: the session token (browsers cannot set headers)."""

    type: Literal["hello"]
    token: str = Field(min_length=1, max_length=200)


class KeyEvent(BaseModel):
    # NaN and infinities are no input a device produces, and no backend stores them in JSON.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    key: KeyName
    down: bool
    t: float = Field(description="Client time of the event (performance.now(), ms).")


class Input(_Message):
    """The participant's input: held keys plus key transitions since the previous message.

    ``axes``/``buttons`` are the raw Gamepad API samples and ``pressure`` a sip-and-puff's
    signed pressure; a trial's ``input`` device says which of them the server reads
    (``stimuli.specs.input_device``, whose index limits are these). Every sample is logged.
    """

    type: Literal["input"]
    seq: int = Field(ge=0)
    t: float = Field(description="Client time (performance.now(), ms).")
    keys: list[KeyName] = Field(default_factory=list, max_length=MAX_KEYS)
    events: list[KeyEvent] = Field(default_factory=list, max_length=MAX_EVENTS)
    axes: list[float] | None = Field(default=None, max_length=MAX_AXES)
    buttons: list[bool] | None = Field(default=None, max_length=MAX_BUTTONS)
    pressure: float | None = None


class Visibility(_Message):
    """The page was hidden or shown again (a hidden tab stops the robot)."""

    type: Literal["visibility"]
    hidden: bool


class Ping(_Message):
    type: Literal["ping"]
    t: float


class Step(_Message):
    """Lock-step servers only (``welcome.clock == "lockstep"``): run ``ticks`` more ticks on
    the latest input, then send the snapshot of the last one."""

    type: Literal["step"]
    ticks: int = Field(ge=1, le=MAX_STEP_TICKS)


ClientMessage = Annotated[Hello | Input | Visibility | Ping | Step, Field(discriminator="type")]
client_message: TypeAdapter[Hello | Input | Visibility | Ping | Step] = TypeAdapter(ClientMessage)


class Control(BaseModel):
    """How the trial is controlled: the world's axes and actions, and the keys that drive them."""

    axes: list[str]
    actions: list[str]
    keys: dict[str, str] = Field(description="Key -> what it does, for the on-screen help.")


class Welcome(_Message):
    type: Literal["welcome"] = "welcome"
    trial_index: int
    tick_hz: float
    tick: int
    t: float = Field(description="Trial time in seconds of the snapshot.")
    resumed: bool
    scene: dict[str, Any]
    snapshot: dict[str, Any]
    control: Control
    clock: ClockKind = Field(
        default="wall",
        description="wall: the server ticks at tick_hz on its own; lockstep (bots and tests, "
        "`remotehri serve --clock lockstep`): a tick runs only when a step message grants it.",
    )
    assistance: dict[str, Any] | None = Field(
        default=None,
        description="The shared-control back end (inference, autonomy, arbitration) when the "
        "trial has one; snapshots then carry its belief, inferred goal and alpha.",
    )


class Snapshot(_Message):
    type: Literal["snapshot"] = "snapshot"
    tick: int
    t: float = Field(description="Trial time in seconds.")
    ack: int = Field(description="Sequence number of the last input message applied.")
    snapshot: dict[str, Any]
    events: list[dict[str, Any]]
    assistance: dict[str, Any] | None = Field(
        default=None, description="belief, inferred_goal and alpha of a shared-control trial"
    )


class Done(_Message):
    type: Literal["done"] = "done"
    success: bool
    summary: dict[str, Any]
    state: dict[str, Any] = Field(description="The SessionState that follows the stored result.")


class FailedTrial(BaseModel):
    """The trial an ``error`` that ends it is about (``trial_failed``, ``storage_failed``,
    ``internal_error``): what a participant can quote to the researcher."""

    index: int = Field(description="The trial's index in the session's order.")
    id: str = Field(description="The trial's id in the experiment file.")
    stimulus_type: str = Field(description="The trial's stimulusType.")


class Error(_Message):
    """A refused message (``bad_message``: the connection goes on), or the reason of the close
    that follows. A trial that ends with 1011 names itself in ``trial``; ``message`` is one
    line, never a traceback (the server's log has that)."""

    type: Literal["error"] = "error"
    code: str
    message: str
    path: str | None = None
    trial: FailedTrial | None = Field(
        default=None,
        exclude_if=lambda trial: trial is None,
        description="The trial that ended (left out of an error that ends no trial).",
    )


class TickReport(BaseModel):
    """How this connection's loop keeps time so far (for diagnostics and the benchmark)."""

    ticks: int
    lateness_p50_ms: float
    lateness_p99_ms: float
    cost_p50_ms: float
    cost_p99_ms: float


class Pong(_Message):
    type: Literal["pong"] = "pong"
    t: float
    server_t: float
    ticks: TickReport | None = None


ServerMessage = Annotated[Welcome | Snapshot | Done | Error | Pong, Field(discriminator="type")]


class CloseCode:
    """Websocket close codes (4xxx are application codes)."""

    NORMAL = 1000
    UNSUPPORTED = 1003
    TOO_BIG = 1009
    #: The trial's world or pipeline failed; the trial was stored as failed.
    INTERNAL_ERROR = 1011
    BAD_REQUEST = 4400
    UNAUTHORIZED = 4401
    NOT_CURRENT = 4404
    REPLACED = 4409
    FLOOD = 4429


LIVE_CLIENT_MESSAGES: tuple[type[BaseModel], ...] = (Hello, Input, Visibility, Ping, Step)
LIVE_SERVER_MESSAGES: tuple[type[BaseModel], ...] = (Welcome, Snapshot, Done, Error, Pong)
