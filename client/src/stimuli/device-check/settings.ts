/**
 * The adjustable settings of a `device-check` trial and their rules, as the server checks them
 * (`stimuli/types/device_check/spec.py`, `input_device.py`): a joystick's dead zone in [0, 1); a
 * pressure device's bands per direction with 0 < soft <= softLimit <= hard <= 1, the release
 * level at most both soft thresholds, and the axis the sensor reports on.
 */
import type { JsonValue } from "../../api/types";
import type { GamepadJoystick, GamepadPressure, InputSpec, PressureThresholds } from "../../input/spec";

export type Settings =
  | { device: "gamepad-joystick"; deadZone: number }
  | { device: "gamepad-pressure"; thresholds: PressureThresholds; axis: number; invert: boolean }
  | { device: "buttons" | "keys" };

/** The settings a check starts from: the spec's own. */
export function initialSettings(spec: InputSpec): Settings {
  if (spec.device === "gamepad-joystick") return { device: spec.device, deadZone: spec.deadZone };
  if (spec.device === "gamepad-pressure")
    return { device: spec.device, thresholds: structuredClone(spec.thresholds), axis: spec.axis, invert: spec.invert };
  return { device: spec.device };
}

/** The spec as the settings change it (what the signal panel reads). */
export function adjustedSpec(spec: InputSpec, settings: Settings): InputSpec {
  if (spec.device === "gamepad-joystick" && settings.device === "gamepad-joystick")
    return { ...spec, deadZone: settings.deadZone } satisfies GamepadJoystick;
  if (spec.device === "gamepad-pressure" && settings.device === "gamepad-pressure") {
    return { ...spec, thresholds: settings.thresholds, axis: settings.axis, invert: settings.invert } satisfies GamepadPressure;
  }
  return spec;
}

/** One problem of the settings: the input's test id and what is wrong. */
export interface SettingProblem {
  field: string;
  message: string;
}

const fmt = (v: number) => String(Math.round(v * 1000) / 1000);

/** What is wrong with `settings` (none: they can be sent). */
export function settingProblems(settings: Settings, axisCount: number | null): SettingProblem[] {
  const problems: SettingProblem[] = [];
  if (settings.device === "gamepad-joystick") {
    if (!(settings.deadZone >= 0 && settings.deadZone < 1))
      problems.push({ field: "dead-zone", message: "The dead zone must be at least 0 and below 1." });
    return problems;
  }
  if (settings.device !== "gamepad-pressure") return problems;
  const { thresholds: t } = settings;
  for (const side of ["puff", "sip"] as const) {
    const band = t[side];
    for (const edge of ["soft", "softLimit", "hard"] as const) {
      const v = band[edge];
      if (!(v > 0 && v <= 1))
        problems.push({ field: `threshold-${side}-${edge}`, message: `${side} ${edge} must be above 0 and at most 1.` });
    }
    if (band.softLimit < band.soft)
      problems.push({
        field: `threshold-${side}-softLimit`,
        message: `${side}: the soft limit must be at least soft (${fmt(band.soft)}).`,
      });
    if (band.hard < band.softLimit)
      problems.push({
        field: `threshold-${side}-hard`,
        message: `${side}: hard must be at least the soft limit (${fmt(band.softLimit)}).`,
      });
  }
  const lowest = Math.min(t.puff.soft, t.sip.soft);
  if (!(t.release > 0 && t.release <= lowest))
    problems.push({
      field: "threshold-release",
      message: `The release level must be above 0 and at most the soft thresholds (${fmt(lowest)}).`,
    });
  if (axisCount !== null && settings.axis >= axisCount)
    problems.push({ field: "pressure-axis", message: `The device has axes 0 to ${axisCount - 1}.` });
  return problems;
}

/** The response's `settings`: only what the participant may adjust; nothing when the check is not adjustable. */
export function responseSettings(settings: Settings, adjustable: boolean): { [key: string]: JsonValue } {
  if (!adjustable) return {};
  if (settings.device === "gamepad-joystick") return { deadZone: settings.deadZone };
  if (settings.device === "gamepad-pressure") return { thresholds: settings.thresholds, axis: settings.axis, invert: settings.invert };
  return {};
}
