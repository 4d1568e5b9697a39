/**
 * Chapter 5's mode-switch assistance on request (Sec. 5.5: "An additional button was provided
 * to request the mode switch assistance"): the server gives the request key this meaning in
 * the welcome's `control.keys` (stimuli/shared_control/pipeline.py) and switches to the mode
 * that best disambiguates the goals when it is pressed.
 */
import type { Control } from "./protocol";

export const DISAMBIGUATE = "disambiguate";

/** The key that asks for the disambiguating mode, or null when the trial has none. */
export function requestKeyOf(keys: Control["keys"]): string | null {
  for (const [key, meaning] of Object.entries(keys)) if (meaning === DISAMBIGUATE) return key;
  return null;
}
