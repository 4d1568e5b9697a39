/**
 * The `interface-calibration` spec as served (`stimuli/types/interface_calibration/spec.py`), and
 * accessors for the keys the generated types keep optional although the server always fills them
 * in.
 */
import type { SpecOf } from "../../api/types";
import type { GamepadPressure, SwitchButtons } from "../../input/spec";

export type CalibrationSpec = SpecOf<"interface-calibration">;
export type Protocol = CalibrationSpec["protocol"];

/** A device read through the Gamepad API: a sip-and-puff's pressure, or switches as buttons. */
export type PadDevice = GamepadPressure | SwitchButtons;

/** Practice prompts before each attempt's test (the server's default: one pass over the prompts). */
export function trainingCount(spec: CalibrationSpec): number {
  return spec.trainingPrompts ?? spec.prompts.length;
}

/** How many attempts the participant may make: `proficiency.maxAttempts`, else 1. */
export function maxAttempts(spec: CalibrationSpec): number {
  return spec.proficiency?.maxAttempts ?? 1;
}

/** The accuracy an attempt must reach, or null without a proficiency criterion. */
export function criterionOf(spec: CalibrationSpec): number | null {
  return spec.proficiency?.accuracy ?? null;
}

/**
 * The device the participant answers with through the Gamepad API, or null: without `input`,
 * and for a `keys` device, the keys of `spec.keys` are the device (they always work anyway);
 * a joystick (which the server refuses here) is no calibration device.
 */
export function padDevice(spec: CalibrationSpec): PadDevice | null {
  const input = spec.input;
  if (input === undefined) return null;
  return input.device === "gamepad-pressure" || input.device === "buttons" ? input : null;
}
