"""Control modes and mode-switching paradigms (dissertation Sec. 3.1.1-3.1.2).

K is the ordered set of the robot's controllable dimensions (``Command.velocity`` order) and
d the interface's dimensionality. When d < |K| the control space is split into control modes
M, each a subset m of K with |m| <= d, whose union is K (Sec. 3.1.2). ``ModeSet`` holds such an
M and checks both conditions; modes may overlap (a cover, e.g. the 2-axis joystick's
{v_x, v_y} and {v_x, v_z} of Table 5.5) unless a strict partition is asked for.

The mode-switch actions A_m available in a mode depend on the paradigm Delta (Sec. 3.1.1),
``ModeSwitching``:

- ``direct``: ms_m to any other mode m, named ``"mode:<k>"``;
- ``unidirectional-cyclic``: ``"mode_next"`` only (modeNext), wrapping from the last mode to
  the first;
- ``bidirectional-cyclic``: ``"mode_next"`` and ``"mode_prev"`` (modePrev), wrapping both ways.

The action names are the worlds' own (``point-robot-modes``, ``robot-arm``,
``robot-arm-6dof``, ``grid-world-modes``, ``grid-world-se2-modes``), and every world
delegates its mode arithmetic here: ``mode_actions`` lists what a world accepts,
``mode_target`` executes any of them whatever the paradigm (the worlds treat the paradigm as a
hint for the interface), ``paradigm_actions`` is what a trial's paradigm offers, and
``ModeSwitching.apply`` enforces the paradigm. Mode indices start at ``first`` (0 for the
point robot and the arms, 1 for RemoteHRI's grid worlds, whose keys ``1``/``2`` chose modes
1 and 2).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, get_args

Paradigm = Literal["direct", "unidirectional-cyclic", "bidirectional-cyclic"]
#: The three paradigms of Sec. 3.1.1, in the dissertation's order.
PARADIGMS: tuple[Paradigm, ...] = get_args(Paradigm)

MODE_NEXT = "mode_next"
MODE_PREV = "mode_prev"
MODE_PREFIX = "mode:"


def direct_action(k: int) -> str:
    """The name of ms_m for the mode with index ``k``: ``"mode:<k>"``."""
    return f"{MODE_PREFIX}{k}"


def parse_direct(action: str) -> int | None:
    """``k`` of a ``"mode:<k>"`` action (ASCII digits only), or None for any other action."""
    if action.startswith(MODE_PREFIX):
        index = action[len(MODE_PREFIX) :]
        if index.isascii() and index.isdigit():
            return int(index)
    return None


def is_mode_action(action: str) -> bool:
    """Whether ``action`` is a mode-switch action: modeNext, modePrev or a ``"mode:..."``.

    A ``"mode:..."`` that names no mode (``"mode:x"``, or a k beyond the modes) still counts:
    it is a mode switch to a missing mode, for ``mode_target`` to refuse with
    ``NoSuchModeError`` (RemoteHRI's grid worlds report it as ``"no_such_mode"``).
    """
    return action in (MODE_NEXT, MODE_PREV) or action.startswith(MODE_PREFIX)


class NoSuchModeError(ValueError):
    """A ``"mode:<k>"`` action whose k names none of the modes (or is no index at all)."""


def mode_actions(n_modes: int, first: int = 0) -> tuple[str, ...]:
    """Every mode action ``mode_target`` executes among ``n_modes`` modes indexed from
    ``first``: modeNext, modePrev, then ms_m of each mode in index order. This is what a world
    accepts whatever its paradigm hint (``mode_actions(3)`` is ``("mode_next", "mode_prev",
    "mode:0", "mode:1", "mode:2")``)."""
    return (MODE_NEXT, MODE_PREV, *(direct_action(k) for k in range(first, first + n_modes)))


def paradigm_actions(paradigm: Paradigm, n_modes: int, first: int = 0) -> tuple[str, ...]:
    """The mode actions paradigm Delta defines over ``n_modes`` modes (Sec. 3.1.1): ms_m of
    every mode (direct), modeNext (unidirectional cyclic), modeNext and modePrev
    (bidirectional cyclic). Unlike ``ModeSwitching.actions`` they are listed even for a
    single mode, where they change nothing: the specs' ``mode_actions()`` that the interface
    offers (``scene()["mode_actions"]``)."""
    if paradigm == "direct":
        return tuple(direct_action(k) for k in range(first, first + n_modes))
    if paradigm == "unidirectional-cyclic":
        return (MODE_NEXT,)
    if paradigm == "bidirectional-cyclic":
        return (MODE_NEXT, MODE_PREV)
    raise ValueError(f"unknown paradigm {paradigm!r}; expected one of {PARADIGMS}")


def mode_target(mode: int, action: str, n_modes: int, first: int = 0) -> int:
    """The mode after ``action`` in ``mode`` among ``n_modes`` modes indexed from ``first``.

    modeNext/modePrev wrap around (Sec. 3.1.1); ``"mode:<k>"`` goes to ``k`` (which may be
    ``mode`` itself: the caller decides whether that counts as a switch). No paradigm is
    enforced (see ``ModeSwitching.apply``). Raises ``NoSuchModeError`` for a ``"mode:..."``
    that names none of the modes, and ``ValueError`` for a non-mode action or a ``mode``
    outside the modes.
    """
    if n_modes < 1:
        raise ValueError(f"n_modes must be at least 1, not {n_modes}")
    if not first <= mode < first + n_modes:
        raise ValueError(f"mode {mode} is not one of the modes {first}..{first + n_modes - 1}")
    if action == MODE_NEXT:
        return (mode - first + 1) % n_modes + first
    if action == MODE_PREV:
        return (mode - first - 1) % n_modes + first
    if not is_mode_action(action):
        raise ValueError(
            f"{action!r} is not a mode action ({MODE_NEXT}, {MODE_PREV}, {MODE_PREFIX}<k>)"
        )
    k = parse_direct(action)
    if k is None or not first <= k < first + n_modes:
        raise NoSuchModeError(f"{action!r} names no mode; modes are {first}..{first + n_modes - 1}")
    return k


@dataclass(frozen=True)
class ControlMode:
    """One control mode m: an ordered subset of K. The order is the order in which the
    interface's axes map onto the mode's dimensions (joystick axis 0 drives ``axes[0]``)."""

    axes: tuple[str, ...]
    name: str | None = None

    def __post_init__(self) -> None:
        if not self.axes:
            raise ValueError("a control mode needs at least one dimension")
        if len(set(self.axes)) != len(self.axes):
            raise ValueError(f"a dimension appears twice in the mode {list(self.axes)}")

    @property
    def label(self) -> str:
        return self.name if self.name is not None else "+".join(self.axes)

    def to_json(self) -> dict[str, Any]:
        return {"axes": list(self.axes), "name": self.name}

    @classmethod
    def from_json(cls, data: dict[str, Any] | Sequence[str]) -> ControlMode:
        """From ``{"axes": [...], "name": ...}`` or a bare list of axis names."""
        if isinstance(data, dict):
            return cls(tuple(data["axes"]), data.get("name"))
        return cls(tuple(data))


@dataclass(frozen=True)
class ModeSet:
    """The control modes M over the controllable dimensions K (Sec. 3.1.2).

    ``dimensions`` is K in ``Command.velocity`` order; ``dimensionality`` is the interface's
    d (``None``: no limit), checked as |m| <= d for every mode; ``partition`` ``True``
    additionally requires the modes to be pairwise disjoint. The union of the modes must be
    K exactly: every dimension is reachable and no mode names an unknown one.
    """

    dimensions: tuple[str, ...]
    modes: tuple[ControlMode, ...]
    dimensionality: int | None = None
    partition: bool = False

    def __post_init__(self) -> None:
        if len(set(self.dimensions)) != len(self.dimensions) or not self.dimensions:
            raise ValueError(f"K must be distinct, non-empty names: {list(self.dimensions)}")
        if not self.modes:
            raise ValueError("M needs at least one control mode")
        known = set(self.dimensions)
        for i, mode in enumerate(self.modes):
            unknown = [axis for axis in mode.axes if axis not in known]
            if unknown:
                raise ValueError(f"mode {i} names {unknown}, which are not in K")
            if self.dimensionality is not None and len(mode.axes) > self.dimensionality:
                raise ValueError(
                    f"mode {i} {list(mode.axes)} has {len(mode.axes)} dimensions; the "
                    f"interface controls at most d = {self.dimensionality} at once"
                )
        covered = {axis for mode in self.modes for axis in mode.axes}
        missing = [axis for axis in self.dimensions if axis not in covered]
        if missing:
            raise ValueError(f"the union of the modes is not K: no mode moves {missing}")
        if self.partition and sum(len(m.axes) for m in self.modes) != len(covered):
            raise ValueError("the modes overlap, so they are not a partition of K")

    @classmethod
    def from_axes(
        cls,
        dimensions: Iterable[str],
        modes: Iterable[Iterable[str]],
        dimensionality: int | None = None,
        partition: bool = False,
    ) -> ModeSet:
        """From lists of axis names: ``ModeSet.from_axes("xyz", [["x"], ["y"], ["z"]], 1)``."""
        return cls(
            tuple(dimensions),
            tuple(ControlMode(tuple(axes)) for axes in modes),
            dimensionality,
            partition,
        )

    @classmethod
    def one_per_dimension(cls, dimensions: Iterable[str]) -> ModeSet:
        """M = {{k} : k in K}, the modes of a 1-D interface (Sec. 3.1.2's sip-and-puff)."""
        dims = tuple(dimensions)
        return cls(dims, tuple(ControlMode((axis,)) for axis in dims), 1, True)

    @property
    def n_modes(self) -> int:
        return len(self.modes)

    @property
    def is_partition(self) -> bool:
        """Whether the modes happen to be pairwise disjoint."""
        return sum(len(m.axes) for m in self.modes) == len(self.dimensions)

    def axis_indices(self, mode: int) -> tuple[int, ...]:
        """Indices into K (``Command.velocity``) of mode ``mode``'s dimensions, in mode order."""
        return tuple(self.dimensions.index(axis) for axis in self.modes[mode].axes)

    def modes_with(self, axis: str) -> tuple[int, ...]:
        """The indices of the modes that move ``axis``."""
        return tuple(i for i, mode in enumerate(self.modes) if axis in mode.axes)

    def to_json(self) -> dict[str, Any]:
        return {
            "dimensions": list(self.dimensions),
            "modes": [mode.to_json() for mode in self.modes],
            "dimensionality": self.dimensionality,
            "partition": self.partition,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ModeSet:
        return cls(
            tuple(data["dimensions"]),
            tuple(ControlMode.from_json(m) for m in data["modes"]),
            data.get("dimensionality"),
            bool(data.get("partition", False)),
        )


@dataclass(frozen=True)
class ModeSwitching:
    """A mode-switching paradigm Delta over ``n_modes`` modes indexed from ``first``
    (Sec. 3.1.1). ``available_actions(m)`` is A_m in mode m, so A(q, m, Delta) of Sec. 3.1.2
    is the control actions plus these."""

    n_modes: int
    paradigm: Paradigm = "bidirectional-cyclic"
    first: int = 0

    def __post_init__(self) -> None:
        if self.n_modes < 1:
            raise ValueError(f"n_modes must be at least 1, not {self.n_modes}")
        if self.paradigm not in PARADIGMS:
            raise ValueError(f"unknown paradigm {self.paradigm!r}; expected one of {PARADIGMS}")

    @property
    def modes(self) -> tuple[int, ...]:
        """The mode indices, ``first`` to ``first + n_modes - 1``."""
        return tuple(range(self.first, self.first + self.n_modes))

    @property
    def actions(self) -> tuple[str, ...]:
        """Every mode action the paradigm ever offers (the keys/buttons an interface needs);
        none with a single mode, where there is nothing to switch to."""
        if self.n_modes == 1:
            return ()
        return paradigm_actions(self.paradigm, self.n_modes, self.first)

    def available_actions(self, mode: int) -> tuple[str, ...]:
        """A_m in ``mode``: ms_m to every other mode (direct), modeNext (unidirectional) or
        modeNext and modePrev (bidirectional; with two modes both lead to the other mode)."""
        self._check(mode)
        if self.paradigm == "direct":
            return tuple(direct_action(k) for k in self.modes if k != mode)
        return self.actions

    def apply(self, mode: int, action: str) -> int:
        """The mode after ``action`` in ``mode``; ``ValueError`` if the paradigm does not offer
        it there (e.g. modePrev under unidirectional cyclic switching)."""
        if action not in self.available_actions(mode):
            raise ValueError(
                f"{action!r} is not available in mode {mode} under {self.paradigm} switching; "
                f"available: {list(self.available_actions(mode))}"
            )
        return mode_target(mode, action, self.n_modes, self.first)

    def distance(self, source: int, target: int) -> int:
        """The fewest mode switches from ``source`` to ``target`` under this paradigm."""
        return len(self.path(source, target))

    def path(self, source: int, target: int) -> tuple[str, ...]:
        """A shortest sequence of mode actions from ``source`` to ``target``; in a tie between
        the two directions (bidirectional, target exactly opposite) modeNext goes first."""
        self._check(source)
        self._check(target)
        if source == target:
            return ()
        if self.paradigm == "direct":
            return (direct_action(target),)
        forward = (target - source) % self.n_modes
        if self.paradigm == "bidirectional-cyclic" and self.n_modes - forward < forward:
            return (MODE_PREV,) * (self.n_modes - forward)
        return (MODE_NEXT,) * forward

    def _check(self, mode: int) -> None:
        if mode not in self.modes:
            raise ValueError(f"mode {mode} is not one of the modes {list(self.modes)}")

    def to_json(self) -> dict[str, Any]:
        return {"n_modes": self.n_modes, "paradigm": self.paradigm, "first": self.first}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ModeSwitching:
        paradigm = data.get("paradigm", "bidirectional-cyclic")
        return cls(int(data["n_modes"]), paradigm, int(data.get("first", 0)))
