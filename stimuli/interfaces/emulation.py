"""The keyboard standing in for a 1-D assistive device (Table 4.1), for participants without
one and for testing: held keys give the continuous actions (soft puff/sip, the left and right
switches), pressed keys the discrete ones (hard puff/sip, the back switch). The arrows mirror
the keyboard's own motion keys; Space is the mode key, as everywhere else on the platform."""

from __future__ import annotations

from stimuli.interfaces.devices import (
    HARD_PUFF,
    HARD_SIP,
    HEAD_BACK,
    HEAD_LEFT,
    HEAD_RIGHT,
    SOFT_PUFF,
    SOFT_SIP,
)

HELD_KEYS: dict[str, dict[str, str]] = {
    "sip-and-puff": {"ArrowUp": SOFT_PUFF, "w": SOFT_PUFF, "ArrowDown": SOFT_SIP, "s": SOFT_SIP},
    "head-array": {
        "ArrowLeft": HEAD_LEFT,
        "a": HEAD_LEFT,
        "ArrowRight": HEAD_RIGHT,
        "d": HEAD_RIGHT,
    },
}
PRESSED_KEYS: dict[str, dict[str, str]] = {
    "sip-and-puff": {" ": HARD_PUFF, "PageUp": HARD_PUFF, "n": HARD_SIP, "PageDown": HARD_SIP},
    "head-array": {" ": HEAD_BACK, "b": HEAD_BACK},
}
LABELS: dict[str, str] = {
    SOFT_PUFF: "soft puff",
    SOFT_SIP: "soft sip",
    HARD_PUFF: "hard puff",
    HARD_SIP: "hard sip",
    HEAD_LEFT: "left switch",
    HEAD_RIGHT: "right switch",
    HEAD_BACK: "back switch",
}


def emulation_keys(device: str) -> dict[str, str]:
    """Key -> interface-level action of ``device`` (held and pressed keys together)."""
    return {**HELD_KEYS[device], **PRESSED_KEYS[device]}
