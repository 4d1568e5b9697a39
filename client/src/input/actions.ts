/**
 * The interface-level actions Phi of the 1-D switch interfaces and their keyboard emulation
 * (`stimuli/interfaces/devices.py`, `stimuli/interfaces/emulation.py`, Table 4.1).
 */

export const SOFT_PUFF = "soft_puff";
export const SOFT_SIP = "soft_sip";
export const HARD_PUFF = "hard_puff";
export const HARD_SIP = "hard_sip";
export const HEAD_LEFT = "left";
export const HEAD_RIGHT = "right";
export const HEAD_BACK = "back";
/** No action. */
export const NONE = "none";
/** The prefix of a gamepad button's action, `button:<k>`. */
export const BUTTON_PREFIX = "button:";

/** The 1-D switch interfaces. */
export type InterfaceName = "sip-and-puff" | "head-array";

/** Phi of each switch interface, in Table 4.1's order (also the default button order). */
export const INTERFACE_ACTIONS: Readonly<Record<InterfaceName, readonly string[]>> = {
  "sip-and-puff": [SOFT_PUFF, SOFT_SIP, HARD_PUFF, HARD_SIP],
  "head-array": [HEAD_LEFT, HEAD_RIGHT, HEAD_BACK],
};

/** Held emulation keys (`emulation.HELD_KEYS`): the actions that act while they last. */
export const HELD_KEYS: Readonly<Record<InterfaceName, Readonly<Record<string, string>>>> = {
  "sip-and-puff": { ArrowUp: SOFT_PUFF, w: SOFT_PUFF, ArrowDown: SOFT_SIP, s: SOFT_SIP },
  "head-array": { ArrowLeft: HEAD_LEFT, a: HEAD_LEFT, ArrowRight: HEAD_RIGHT, d: HEAD_RIGHT },
};

/** Pressed emulation keys (`emulation.PRESSED_KEYS`): the actions that are events. */
export const PRESSED_KEYS: Readonly<Record<InterfaceName, Readonly<Record<string, string>>>> = {
  "sip-and-puff": { " ": HARD_PUFF, PageUp: HARD_PUFF, n: HARD_SIP, PageDown: HARD_SIP },
  "head-array": { " ": HEAD_BACK, b: HEAD_BACK },
};

/** The actions that are events, once per press or breath (`device_input.EVENT_ACTIONS`). */
export const EVENT_ACTIONS: ReadonlySet<string> = new Set(Object.values(PRESSED_KEYS).flatMap((table) => Object.values(table)));

/** Key -> action of the interface's keyboard emulation (`emulation.emulation_keys`). */
export function emulationKeys(name: InterfaceName): Record<string, string> {
  return { ...HELD_KEYS[name], ...PRESSED_KEYS[name] };
}

/** A `KeyboardEvent.key` as the server compares it: a single character in lower case (`keyboard.normalise_key`). */
export function normaliseKey(key: string): string {
  return [...key].length === 1 ? key.toLowerCase() : key;
}

/** `"button:<k>"`'s k (0..31), or null for any other name (`input_device._button_index`). */
export function buttonIndex(name: string): number | null {
  if (!name.startsWith(BUTTON_PREFIX)) return null;
  const k = name.slice(BUTTON_PREFIX.length);
  return /^[0-9]+$/.test(k) && Number(k) < 32 ? Number(k) : null;
}

const LABELS: Readonly<Record<string, string>> = {
  [SOFT_PUFF]: "Soft puff",
  [SOFT_SIP]: "Soft sip",
  [HARD_PUFF]: "Hard puff",
  [HARD_SIP]: "Hard sip",
  [HEAD_LEFT]: "Left switch",
  [HEAD_RIGHT]: "Right switch",
  [HEAD_BACK]: "Back switch",
  [NONE]: "None",
  mode_next: "Next mode",
  mode_prev: "Previous mode",
};

/**
 * What the participant reads for an action: `"soft_puff"` -> "Soft puff", `"left"` -> "Left
 * switch" (`emulation.LABELS`, capitalised), `"button:0"` -> "Button 1", `"mode:0"` -> "Mode 1"
 * (modes and buttons count from 1 on screen); anything else with its underscores as spaces and
 * a capital first letter.
 */
export function actionLabel(phi: string): string {
  const known = LABELS[phi];
  if (known !== undefined) return known;
  const b = buttonIndex(phi);
  if (b !== null) return `Button ${b + 1}`;
  const mode = /^mode:([0-9]+)$/.exec(phi);
  if (mode) return `Mode ${Number(mode[1]) + 1}`;
  const words = phi.replace(/_/g, " ");
  return words.charAt(0).toUpperCase() + words.slice(1);
}
