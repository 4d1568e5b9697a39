"""``input``: the assistive device a live trial is controlled with, and how its raw samples map
(dissertation Sec. 3.1.1-3.1.2, Table 4.1, Sec. 4.4.1, Fig. 5.5, Table 7.2).

A ``point-robot-modes`` or ``robot-arm-6dof`` trial may carry one of

.. code-block:: json

    "input": {"device": "gamepad-joystick", "deadZone": 0.15, "axes": [0, 1],
              "invert": [false, true], "modeButtons": {"mode:0": 0, "mode:1": 1}}
    "input": {"device": "gamepad-pressure", "axis": 0,
              "thresholds": {"puff": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
                             "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
                             "release": 0.05}}
    "input": {"device": "buttons", "interface": "head-array",
              "map": {"button:0": "left", "button:1": "right", "button:2": "back"}}
    "input": {"device": "keys", "interface": "sip-and-puff",
              "keys": {"ArrowUp": "soft_puff", "ArrowDown": "soft_sip", " ": "hard_puff"}}

- ``gamepad-joystick``: a 2-axis (``axes`` two gamepad axis indices) or 3-axis (a third, the
  twist) proportional joystick through the Gamepad API, d = len(axes). Axis i drives the
  active mode's i-th dimension (mode order: Fig. 5.5's joystick modes, Table 7.2's 2D and 3D
  paradigms). ``modeButtons`` maps each mode action of the trial's paradigm to a button:
  one per mode (``"mode:<k>"``) under direct switching, ``mode_next``/``mode_prev`` under cyclic.
- ``gamepad-pressure``: a sip-and-puff's analog pressure on gamepad axis ``axis`` (puff
  positive; ``invert`` for a sensor that reads the other way), classified on the server into
  soft/hard sip/puff by ``stimuli.interfaces.sip_and_puff``; one breath gives one hard action
  (the pressure must fall below ``thresholds.release`` before the next).
- ``buttons``: switches presenting as gamepad buttons (a head array's three switches, a
  commercial sip-and-puff that emulates joystick buttons): ``map`` from ``"button:<k>"`` to
  the ``interface``'s interface-level actions (Table 4.1).
- ``keys``: a device that emulates a keyboard, or the keyboard standing in for one:
  ``keys`` from ``KeyboardEvent.key`` to the ``interface``'s actions.

Every device also takes ``keys``, keyboard stand-ins to pilot a study without the hardware
(``{"ArrowUp": "soft_puff"}``; for the joystick ``"+i"``/``"-i"``, full deflection of joystick
axis i, or a mode action). Soft puff/sip and the left/right switches act while held; hard
puff/sip and the back switch once per press or breath.

The trial must suit the device (Sec. 3.1.2, |m| <= d): a 1-D device (pressure, buttons, keys)
needs one-dimensional modes and a paradigm it has switches for (no direct switching; no
modePrev on a head array, Sec. 5.5), an n-axis joystick modes of at most n dimensions; with
``sharedControl.interface`` the device must be that interface (the joystick has no discrete
interface-level actions for chapter 4's layer). Errors name the JSON path of the offending
key (``input.axes``, ``input.modeButtons.mode:3``, ``input.thresholds.sip.hard``).

Defaults (this platform's choices; the dissertation gives no device settings):

- ``deadZone`` 0.15 of full deflection, radial: browser gamepads report a resting stick at up
  to about 0.1;
- ``axes`` [0, 1], the Standard Gamepad left stick; ``invert`` [false, true] (+ false for a
  twist): the Gamepad API's y axis points down, so pushing the stick forward is positive;
- ``modeButtons``: ``mode:<k>`` on button k (direct), ``mode_next`` on button 0 and
  ``mode_prev`` on button 1 (cyclic), as ``devices.default_mapping`` lays them out;
- ``gamepad-pressure``: axis 0 (an adapter with one analog channel reports it first), not
  inverted; thresholds ``sip_and_puff``'s (soft 0.1, soft limit 0.4, hard 0.6 of full scale,
  both directions) and ``release`` 0.05, half the neutral band: the breath is over;
- ``buttons``: a head array, ``button:0..2`` = left, right, back; for a sip-and-puff
  ``button:0..3`` = soft puff, soft sip, hard puff, hard sip (Table 4.1's order);
- ``keys``: for the 1-D devices the platform's emulation (``emulation.emulation_keys``: arrows
  and W/S or A/D held, Space/PageUp/N/PageDown or Space/B pressed); for the joystick the arrows
  and WASD for axes 0 and 1, Q/E for the twist, digits for direct mode switches, Space/N for
  ``mode_next``/``mode_prev``. A ``keys`` device defaults to a sip-and-puff.

After validation every default is filled in, so the served spec tells the client exactly which
axes, buttons and keys the server reads.

``showSignal`` (default false): the participant sees the device's live signal (the pressure
against its bands, the stick against its dead zone, the lit buttons) and the action it reads
as, beside the world: for practice trials.

``useDeviceCheck`` (default true): the trial takes the dead zone (joystick) or the thresholds,
axis and inversion (pressure) the participant set in the session's latest earlier
``device-check`` trial of the same ``device`` (``stimuli.types.device_check.spec``,
``server.services.device_settings``) instead of its own; false keeps the trial's own.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal, Self

from pydantic import BeforeValidator, Field, model_validator

from stimuli.interfaces.device_input import (
    Breath,
    DeviceReader,
    JoystickInput,
    SwitchInput,
)
from stimuli.interfaces.devices import (
    BUTTON_PREFIX,
    INTERFACES,
    KEY_MODE_NEXT,
    KEY_MODE_PREV,
    button,
    default_mapping,
)
from stimuli.interfaces.emulation import emulation_keys
from stimuli.interfaces.mapping import CommandMapper, ControlMapping, ProportionalMapping
from stimuli.interfaces.modes import (
    MODE_NEXT,
    MODE_PREV,
    ModeSet,
    ModeSwitching,
    Paradigm,
    parse_direct,
)
from stimuli.interfaces.sip_and_puff import Bands, SipPuffThresholds
from stimuli.specs.base import Loc, Problem, raise_problems, refuse
from stimuli.specs.shared_control import SharedControlSpec, StrictPart

#: The protocol's limits (``server.services.live.protocol.Input``): axes and buttons per message.
MAX_AXES = 16
MAX_BUTTONS = 32
MAX_KEY_LENGTH = 32

AxisIndex = Annotated[int, Field(ge=0, lt=MAX_AXES)]
ButtonIndex = Annotated[int, Field(ge=0, lt=MAX_BUTTONS)]
KeyName = Annotated[str, Field(min_length=1, max_length=MAX_KEY_LENGTH)]
Level = Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)]
Interface = Literal["sip-and-puff", "head-array"]

# Held keys per joystick axis: (positive, negative), as ``keyboard.AXIS_KEYS`` binds x, y, theta.
_STICK_KEYS: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...] = (
    (("ArrowRight", "d"), ("ArrowLeft", "a")),
    (("ArrowUp", "w"), ("ArrowDown", "s")),
    (("q",), ("e",)),
)
_DEFAULT_BUTTONS: dict[str, tuple[str, ...]] = {
    "head-array": INTERFACES["head-array"].discrete_actions,
    "sip-and-puff": INTERFACES["sip-and-puff"].discrete_actions,
}


def _wide(modes: Sequence[Sequence[str]], width: int) -> list[str]:
    return [
        f"mode {i} {list(axes)} has {len(axes)}"
        for i, axes in enumerate(modes)
        if len(axes) > width
    ]


class InputPart(StrictPart):
    """What every device spec offers: its fit to a trial, and the reader of its samples."""

    if TYPE_CHECKING:
        # Every device declares it as its own Literal (pydantic must not see it here: the
        # field would move to the front of every device's schema).
        device: str

    #: The fields a ``device-check`` trial lets the participant set, and the ones its response
    #: must carry (``stimuli.types.device_check.spec``).
    CHECK_SETTINGS: ClassVar[tuple[str, ...]] = ()
    CHECK_REQUIRED: ClassVar[tuple[str, ...]] = ()

    useDeviceCheck: bool = Field(
        default=True,
        description="take the dead zone / thresholds the participant set in the session's "
        "latest device-check trial of the same device; false: this spec's own",
    )
    showSignal: bool = Field(
        default=False,
        description="show the participant the device's live signal and the action it reads "
        "as beside the world (practice trials)",
    )

    def standalone(self) -> Self:
        """A copy with the defaults that need no trial filled in (a ``device-check`` trial has
        no world): all of them but a joystick's mode buttons and mode-switch keys."""
        return self

    def assistive_interface(self) -> str | None:
        """The 1-D discrete interface the device presents (a switch device's
        ``interface_name``); None for a joystick."""
        return None

    def with_settings(self, settings: Mapping[str, Any]) -> Self:
        """A copy carrying a device check's ``settings`` (only ``CHECK_SETTINGS`` are read),
        re-validated: a ``ValidationError`` if they do not fit. The settings touch nothing
        the fit to a trial checks (keys, buttons, modes), so a fitted device stays fitted."""
        update = {k: settings[k] for k in self.CHECK_SETTINGS if k in settings}
        if not update:
            return self
        return type(self).model_validate({**self.model_dump(), **update})

    def fitted(
        self,
        modes: Sequence[Sequence[str]],
        paradigm: Paradigm,
        shared: SharedControlSpec | None,
    ) -> tuple[Self, list[Problem]]:
        """A copy with the trial's defaults filled in, and what makes it unfit for the trial
        (JSON paths relative to ``input``)."""
        raise NotImplementedError

    def reader(
        self, dimensions: Sequence[str], modes: Sequence[Sequence[str]], paradigm: Paradigm
    ) -> DeviceReader:
        """The per-tick reader of this device for a world with controllable dimensions
        ``dimensions`` (K, ``Command.velocity`` order) and ``modes`` in the trial's order."""
        raise NotImplementedError

    def _checked(self, modes: Sequence[Sequence[str]], paradigm: Paradigm) -> Self:
        fitted, problems = self.fitted(modes, paradigm, None)
        if problems:
            raise ValueError(
                "; ".join(f"input.{'.'.join(map(str, loc))}: {m}" for loc, m in problems)
            )
        return fitted

    def _key_conflicts(
        self, keys: dict[str, str], shared: SharedControlSpec | None
    ) -> list[Problem]:
        request = shared.disambiguation.requestKey if shared and shared.disambiguation else None
        if request is not None and request in keys:
            return [(("keys", request), "is sharedControl.disambiguation's request key")]
        return []


class GamepadJoystick(InputPart):
    """A 2- or 3-axis proportional joystick through the Gamepad API: joystick axis i (gamepad
    axis ``axes[i]``) drives the active mode's i-th dimension through a radial dead zone;
    ``modeButtons`` switch modes (one button per mode under direct switching, next and
    previous under cyclic switching)."""

    device: Literal["gamepad-joystick"]
    CHECK_SETTINGS: ClassVar[tuple[str, ...]] = ("deadZone",)
    CHECK_REQUIRED: ClassVar[tuple[str, ...]] = ("deadZone",)
    deadZone: float = Field(
        default=0.15, ge=0.0, lt=1.0, description="radial, fraction of full deflection"
    )
    axes: list[AxisIndex] = Field(
        default_factory=lambda: [0, 1],
        min_length=2,
        max_length=3,
        description="gamepad axis indices driving the mode's dimensions in order; a third "
        "is the twist",
    )
    invert: list[bool] | None = Field(
        default=None, description="per axis; null: the second (the Gamepad API's y) inverted"
    )
    modeButtons: dict[str, ButtonIndex] | None = Field(
        default=None, description="mode action -> gamepad button; null: the paradigm's default"
    )
    keys: dict[KeyName, str] | None = Field(
        default=None, description="keyboard stand-ins: key -> '+i'/'-i' (axis i) or a mode action"
    )

    @model_validator(mode="after")
    def _own(self) -> GamepadJoystick:
        problems: list[Problem] = [
            (("axes", i), f"gamepad axis {a} is already joystick axis {self.axes.index(a)}")
            for i, a in enumerate(self.axes)
            if a in self.axes[:i]
        ]
        if self.invert is None:
            self.invert = [False, True, False][: len(self.axes)]
        elif len(self.invert) != len(self.axes):
            problems.append(
                (
                    ("invert",),
                    f"needs one entry per axis ({len(self.axes)}), not {len(self.invert)}",
                )
            )
        for key, meaning in (self.keys or {}).items():
            if meaning[:1] in ("+", "-"):
                index = meaning[1:]
                if not (index.isascii() and index.isdigit() and int(index) < len(self.axes)):
                    problems.append(
                        (
                            ("keys", key),
                            f"{meaning!r}: the joystick has axes 0..{len(self.axes) - 1}",
                        )
                    )
        refuse(problems, self)
        return self

    def standalone(self) -> Self:
        if self.keys is not None:
            return self
        return self.model_copy(update={"keys": _axis_keys(len(self.axes))})

    def fitted(
        self,
        modes: Sequence[Sequence[str]],
        paradigm: Paradigm,
        shared: SharedControlSpec | None,
    ) -> tuple[Self, list[Problem]]:
        width = len(self.axes)
        problems: list[Problem] = [
            (
                ("axes",),
                f"a {width}-axis joystick moves at most {width} dimensions at once "
                f"(|m| <= d, Sec. 3.1.2), but {wide}",
            )
            for wide in _wide(modes, width)
        ]
        switching = ModeSwitching(len(modes), paradigm)
        needed = switching.actions
        buttons = self.modeButtons
        if buttons is None:
            buttons = _default_mode_buttons(switching)
        else:
            problems += _check_mode_buttons(buttons, needed, paradigm)
        keys = self.keys
        if keys is None:
            keys = _default_stick_keys(width, switching)
        else:
            problems += [
                (("keys", key), f"{meaning!r} is neither +/-<axis> nor one of {list(needed)}")
                for key, meaning in keys.items()
                if meaning[:1] not in ("+", "-") and meaning not in needed
            ]
        if shared is not None and shared.interface is not None:
            problems.append(
                (
                    ("device",),
                    f"sharedControl.interface assists a {shared.interface.device}; a joystick "
                    "measures no discrete interface-level actions for it",
                )
            )
        problems += self._key_conflicts(keys, shared)
        return self.model_copy(update={"modeButtons": buttons, "keys": keys}), problems

    def reader(
        self, dimensions: Sequence[str], modes: Sequence[Sequence[str]], paradigm: Paradigm
    ) -> JoystickInput:
        spec = self._checked(modes, paradigm)
        width = len(spec.axes)
        switching = ModeSwitching(len(modes), paradigm)
        buttons = spec.modeButtons or {}
        mapper = CommandMapper(
            ModeSet.from_axes(dimensions, modes, width),
            switching,
            ControlMapping.from_dict({action: button(b) for action, b in buttons.items()}),
            # The radial dead zone is applied before; the mapping only orders the axes.
            ProportionalMapping(width, deadzone=0.0),
        )
        return JoystickInput(
            mapper,
            spec.axes,
            spec.invert or [False] * width,
            spec.deadZone,
            {b: action for action, b in buttons.items()},
            spec.keys or {},
        )


def _default_mode_buttons(switching: ModeSwitching) -> dict[str, int]:
    if switching.paradigm == "direct":
        return {a: k for a in switching.actions if (k := parse_direct(a)) is not None}
    return {action: i for i, action in enumerate(switching.actions)}


def _check_mode_buttons(
    buttons: dict[str, int], needed: Sequence[str], paradigm: Paradigm
) -> list[Problem]:
    problems: list[Problem] = []
    owner: dict[int, str] = {}
    for action, b in buttons.items():
        if action not in needed:
            offered = ", ".join(needed) or "none, with a single mode"
            problems.append(
                (("modeButtons", action), f"{paradigm} switching offers {offered}, not {action!r}")
            )
        elif b in owner:
            problems.append((("modeButtons", action), f"button {b} is already {owner[b]}'s"))
        else:
            owner[b] = action
    missing = [a for a in needed if a not in buttons]
    if missing:
        problems.append((("modeButtons",), f"no button for {', '.join(missing)}"))
    return problems


def _axis_keys(width: int) -> dict[str, str]:
    """The held keys of the joystick's ``width`` axes (arrows and WASD, Q/E for the twist)."""
    keys: dict[str, str] = {}
    for i, (plus, minus) in enumerate(_STICK_KEYS[:width]):
        keys.update(dict.fromkeys(plus, f"+{i}"))
        keys.update(dict.fromkeys(minus, f"-{i}"))
    return keys


def _default_stick_keys(width: int, switching: ModeSwitching) -> dict[str, str]:
    keys = _axis_keys(width)
    cyclic = {MODE_NEXT: KEY_MODE_NEXT, MODE_PREV: KEY_MODE_PREV}
    for action in switching.actions:
        k = parse_direct(action)
        if k is not None and k <= 9:
            keys[str(k)] = action
        elif action in cyclic:
            keys[cyclic[action]] = action
    return keys


class SwitchPart(InputPart):
    """A 1-D discrete interface (sip-and-puff or head array, d = 1): its checks and defaults."""

    keys: dict[KeyName, str] | None = Field(
        default=None, description="key -> interface-level action; null: the emulation's keys"
    )

    @property
    def interface_name(self) -> Interface:
        raise NotImplementedError

    def assistive_interface(self) -> str | None:
        return self.interface_name

    #: Where a misfit of the interface itself is reported.
    INTERFACE_LOC: ClassVar[Loc] = ("interface",)

    @model_validator(mode="after")
    def _own_keys(self) -> SwitchPart:
        phis = INTERFACES[self.interface_name].discrete_actions
        refuse(
            [
                (
                    ("keys", key),
                    f"{phi!r} is not an action of the {self.interface_name} {list(phis)}",
                )
                for key, phi in (self.keys or {}).items()
                if phi not in phis
            ],
            self,
        )
        return self

    def fitted(
        self,
        modes: Sequence[Sequence[str]],
        paradigm: Paradigm,
        shared: SharedControlSpec | None,
    ) -> tuple[Self, list[Problem]]:
        name = self.interface_name
        problems: list[Problem] = [
            (
                self.INTERFACE_LOC,
                f"a {name} moves one dimension at a time (d = 1, Sec. 3.1.2), but {wide}",
            )
            for wide in _wide(modes, 1)
        ]
        keys = emulation_keys(name) if self.keys is None else self.keys
        try:
            f = default_mapping(name, ModeSwitching(len(modes), paradigm))
        except ValueError as error:
            problems.append((self.INTERFACE_LOC, str(error)))
        else:
            problems += self._uncovered([phi for _, phi in f.pairs], keys)
        if shared is not None and shared.interface is not None and shared.interface.device != name:
            problems.append(
                (
                    self.INTERFACE_LOC,
                    f"sharedControl.interface assists a {shared.interface.device}, not a {name}",
                )
            )
        problems += self._key_conflicts(keys, shared)
        return self.model_copy(update=self._defaults(keys)), problems

    def standalone(self) -> Self:
        keys = emulation_keys(self.interface_name) if self.keys is None else self.keys
        return self.model_copy(update=self._defaults(keys))

    def _uncovered(self, used: list[str], keys: dict[str, str]) -> list[Problem]:
        """The actions f uses that the device cannot produce."""
        return []

    def _defaults(self, keys: dict[str, str]) -> dict[str, Any]:
        return {"keys": keys}

    def _buttons(self) -> dict[int, str]:
        return {}

    def _breath(self) -> Breath | None:
        return None

    def reader(
        self, dimensions: Sequence[str], modes: Sequence[Sequence[str]], paradigm: Paradigm
    ) -> SwitchInput:
        spec = self._checked(modes, paradigm)
        switching = ModeSwitching(len(modes), paradigm)
        mapper = CommandMapper(
            ModeSet.from_axes(dimensions, modes, 1),
            switching,
            default_mapping(self.interface_name, switching),
        )
        return SwitchInput(mapper, spec._buttons(), spec.keys or {}, spec._breath())


class PressureBand(StrictPart):
    """The magnitude thresholds of one direction (``sip_and_puff.Bands``): neutral below
    ``soft``, soft up to ``softLimit``, the hysteresis band up to ``hard``, then hard."""

    soft: Level = 0.1
    softLimit: Level = 0.4
    hard: Level = 0.6

    @model_validator(mode="after")
    def _ordered(self) -> PressureBand:
        problems: list[Problem] = []
        if self.softLimit < self.soft:
            problems.append((("softLimit",), f"must be at least soft ({self.soft:g})"))
        if self.hard < self.softLimit:
            problems.append((("hard",), f"must be at least softLimit ({self.softLimit:g})"))
        refuse(problems, self)
        return self

    def bands(self) -> Bands:
        return Bands(self.soft, self.softLimit, self.hard)


class PressureThresholds(StrictPart):
    """The bands of puffs and sips, and the release level that ends a breath."""

    puff: PressureBand = Field(default_factory=PressureBand)
    sip: PressureBand = Field(default_factory=PressureBand)
    release: Level = Field(
        default=0.05, description="|p| below which a breath has ended (at most both soft)"
    )

    @model_validator(mode="after")
    def _release(self) -> PressureThresholds:
        lowest = min(self.puff.soft, self.sip.soft)
        if self.release > lowest:
            refuse([(("release",), f"must be at most the soft thresholds ({lowest:g})")], self)
        return self

    def classifier(self) -> SipPuffThresholds:
        return SipPuffThresholds(self.puff.bands(), self.sip.bands())


class GamepadPressure(SwitchPart):
    """A sip-and-puff's analog pressure on gamepad axis ``axis`` (puff positive), classified
    into soft/hard sip/puff by ``thresholds``; one breath gives one hard action."""

    device: Literal["gamepad-pressure"]
    CHECK_SETTINGS: ClassVar[tuple[str, ...]] = ("thresholds", "axis", "invert")
    CHECK_REQUIRED: ClassVar[tuple[str, ...]] = ("thresholds",)
    axis: AxisIndex = 0
    invert: bool = False
    thresholds: PressureThresholds = Field(default_factory=PressureThresholds)

    INTERFACE_LOC: ClassVar[Loc] = ("device",)

    @property
    def interface_name(self) -> Interface:
        return "sip-and-puff"

    def _breath(self) -> Breath:
        t = self.thresholds
        return Breath(self.axis, self.invert, t.classifier(), t.release)


class SwitchButtons(SwitchPart):
    """Switches presenting as gamepad buttons (a head array's switches, a sip-and-puff that
    emulates joystick buttons): ``map`` from ``button:<k>`` to the interface's actions."""

    device: Literal["buttons"]
    interface: Interface = "head-array"
    map: dict[str, str] | None = Field(
        default=None, description="'button:<k>' -> interface-level action; null: Table 4.1's order"
    )

    @property
    def interface_name(self) -> Interface:
        return self.interface

    @model_validator(mode="after")
    def _own_map(self) -> SwitchButtons:
        phis = INTERFACES[self.interface].discrete_actions
        problems: list[Problem] = []
        for name, phi in (self.map or {}).items():
            if _button_index(name) is None:
                problems.append(
                    (("map", name), f"is not {BUTTON_PREFIX}<k> with k in 0..{MAX_BUTTONS - 1}")
                )
            elif phi not in phis:
                problems.append(
                    (("map", name), f"{phi!r} is not an action of the {self.interface}")
                )
        refuse(problems, self)
        return self

    def _map(self) -> dict[str, str]:
        if self.map is not None:
            return self.map
        return {button(k): phi for k, phi in enumerate(_DEFAULT_BUTTONS[self.interface])}

    def _uncovered(self, used: list[str], keys: dict[str, str]) -> list[Problem]:
        mapped = set(self._map().values())
        missing = [phi for phi in used if phi not in mapped]
        return [(("map",), f"no button for {', '.join(missing)}")] if missing else []

    def _defaults(self, keys: dict[str, str]) -> dict[str, Any]:
        return {"keys": keys, "map": self._map()}

    def _buttons(self) -> dict[int, str]:
        return {
            k: phi for name, phi in self._map().items() if (k := _button_index(name)) is not None
        }


class KeyboardDevice(SwitchPart):
    """A device that emulates a keyboard, or the keyboard standing in for one: ``keys`` from
    ``KeyboardEvent.key`` to the interface's actions."""

    device: Literal["keys"]
    interface: Interface = "sip-and-puff"

    @property
    def interface_name(self) -> Interface:
        return self.interface

    def _uncovered(self, used: list[str], keys: dict[str, str]) -> list[Problem]:
        missing = [phi for phi in used if phi not in keys.values()]
        return [(("keys",), f"no key for {', '.join(missing)}")] if missing else []


def _button_index(name: str) -> int | None:
    if not name.startswith(BUTTON_PREFIX):
        return None
    k = name[len(BUTTON_PREFIX) :]
    return int(k) if k.isascii() and k.isdigit() and int(k) < MAX_BUTTONS else None


DEVICES: dict[str, type[InputPart]] = {
    "gamepad-joystick": GamepadJoystick,
    "gamepad-pressure": GamepadPressure,
    "buttons": SwitchButtons,
    "keys": KeyboardDevice,
}


def _by_device(value: Any) -> Any:
    # Dispatched here rather than by pydantic's discriminator, whose errors carry the tag in
    # their path (input.gamepad-joystick.axes instead of input.axes).
    if not isinstance(value, dict):
        return value
    kind = value.get("device")
    model = DEVICES.get(kind) if isinstance(kind, str) else None
    if model is None:
        raise_problems([(("device",), f"must be one of {', '.join(DEVICES)}, not {kind!r}")], value)
    return model.model_validate(value)


AnyDevice = GamepadJoystick | GamepadPressure | SwitchButtons | KeyboardDevice
#: The type of a trial's ``input`` field.
InputDevice = Annotated[AnyDevice, Field(discriminator="device"), BeforeValidator(_by_device)]


def fit_input(
    device: AnyDevice | None,
    modes: Sequence[Sequence[str]],
    paradigm: Paradigm,
    shared: SharedControlSpec | None,
) -> AnyDevice | None:
    """``device`` completed for a trial with ``modes`` (axis names, in the trial's order) and
    ``paradigm``; a ``ValidationError`` at ``input.<path>`` when it does not fit."""
    if device is None:
        return None
    fitted, problems = device.fitted(modes, paradigm, shared)
    refuse([(("input", *loc), message) for loc, message in problems], device.model_dump())
    return fitted
