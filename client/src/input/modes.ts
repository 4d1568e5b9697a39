/**
 * The mode-switch actions a paradigm offers (`stimuli/interfaces/modes.py`, Sec. 3.1.1):
 * `"mode:<k>"` per mode (direct), `"mode_next"` (unidirectional cyclic), `"mode_next"` and
 * `"mode_prev"` (bidirectional cyclic). Modes are indexed from 0.
 */

export const MODE_NEXT = "mode_next";
export const MODE_PREV = "mode_prev";
export const MODE_PREFIX = "mode:";

/** The mode-switching paradigms Delta. */
export type Paradigm = "direct" | "unidirectional-cyclic" | "bidirectional-cyclic";

/** `"mode:<k>"`, the direct switch to mode k. */
export function directAction(k: number): string {
  return `${MODE_PREFIX}${k}`;
}

/** k of `"mode:<k>"` (ASCII digits only), or null for any other action (`modes.parse_direct`). */
export function parseDirect(action: string): number | null {
  if (!action.startsWith(MODE_PREFIX)) return null;
  const k = action.slice(MODE_PREFIX.length);
  return /^[0-9]+$/.test(k) ? Number(k) : null;
}

/**
 * Every mode action the paradigm offers over `modeCount` modes (`ModeSwitching.actions`):
 * none with a single mode, where there is nothing to switch to, nor for an unknown paradigm.
 */
export function switchActions(modeCount: number, paradigm: string): string[] {
  if (modeCount <= 1) return [];
  if (paradigm === "direct") return Array.from({ length: modeCount }, (_, k) => directAction(k));
  if (paradigm === "unidirectional-cyclic") return [MODE_NEXT];
  if (paradigm === "bidirectional-cyclic") return [MODE_NEXT, MODE_PREV];
  return [];
}

/** What a mode action does, in the participant's words: "next mode", "switch to mode 1" (modes count from 1 on screen). */
export function modeActionText(action: string): string {
  if (action === MODE_NEXT) return "next mode";
  if (action === MODE_PREV) return "previous mode";
  const k = parseDirect(action);
  return k === null ? action.replace(/_/g, " ") : `switch to mode ${k + 1}`;
}
