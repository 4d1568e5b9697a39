/**
 * What the participant's device does in this trial, for the always-visible help: one row per
 * control (the stick, a button, a breath, a key group), mirroring the server's reading of the
 * device (`device_input.py`) and the true mapping f (`devices.default_mapping`).
 */

import { keyName } from "./keyNames";
import { actionLabel, buttonIndex } from "./actions";
import { defaultMapping, taskText } from "./mapping";
import { modeActionText } from "./modes";
import { buttonMap, interfaceOf, modeButtons, switchKeys, type InputSpec } from "./spec";

/** One row of the device help. */
export interface DeviceHelpRow {
  /** The control: "Stick", "Button 1 (index 0)", "Soft puff", "↑ / W". */
  control: string;
  /** What it does: "move in the active mode", "next mode". */
  text: string;
}

/** A button as the participant (1-based) and the experimenter (the Gamepad API's index) read it. */
function buttonName(k: number): string {
  return `Button ${k + 1} (index ${k})`;
}

/** The display names of keys: arrows and Space first, then single characters, then the rest. */
function keyNames(keys: readonly string[]): string {
  const rank = (key: string) => (key.startsWith("Arrow") || key === " " ? 0 : [...key].length === 1 ? 1 : 2);
  const names = [...keys].sort((a, b) => rank(a) - rank(b) || a.localeCompare(b)).map(keyName);
  return [...new Set(names)].join(" / ");
}

/**
 * The help rows of `spec` in a trial with `modeCount` modes under `paradigm`.
 *
 * - joystick: the stick ("move in the active mode"), the twist with a third axis, then one
 *   row per mode button in button order;
 * - pressure: soft puff and soft sip (motion), then the hard breaths f uses (hard puff: next
 *   mode; hard sip: previous mode, only under bidirectional switching);
 * - buttons: one row per mapped button whose action f uses, in button order;
 * - keys: one row per action f uses, with the keys that produce it.
 *
 * Actions f does not use (hard sip under unidirectional switching, any mode action with a
 * single mode) get no row: they do nothing in the trial.
 */
export function deviceHelpRows(spec: InputSpec, modeCount: number, paradigm: string): DeviceHelpRow[] {
  if (spec.device === "gamepad-joystick") {
    const rows: DeviceHelpRow[] = [{ control: "Stick", text: "move in the active mode" }];
    if (spec.axes.length >= 3) rows.push({ control: "Twist", text: "move the active mode's third direction" });
    const buttons = Object.entries(modeButtons(spec, modeCount, paradigm)).sort(([, a], [, b]) => a - b);
    for (const [action, k] of buttons) rows.push({ control: buttonName(k), text: modeActionText(action) });
    return rows;
  }
  const f = defaultMapping(interfaceOf(spec), modeCount, paradigm);
  const text = new Map(f.map(({ task, phi }) => [phi, taskText(task)]));
  if (spec.device === "gamepad-pressure") {
    return f.map(({ task, phi }) => ({ control: actionLabel(phi), text: taskText(task) }));
  }
  if (spec.device === "buttons") {
    const rows: { k: number; row: DeviceHelpRow }[] = [];
    for (const [name, phi] of Object.entries(buttonMap(spec))) {
      const k = buttonIndex(name);
      const meaning = text.get(phi);
      if (k !== null && meaning !== undefined) {
        rows.push({ k, row: { control: buttonName(k), text: `${actionLabel(phi)}: ${meaning}` } });
      }
    }
    return rows.sort((a, b) => a.k - b.k).map(({ row }) => row);
  }
  const keys = Object.entries(switchKeys(spec));
  return f
    .map(({ task, phi }) => ({
      keys: keys.filter(([, action]) => action === phi).map(([key]) => key),
      row: { control: "", text: `${actionLabel(phi)}: ${taskText(task)}` },
    }))
    .filter(({ keys: bound }) => bound.length > 0)
    .map(({ keys: bound, row }) => ({ ...row, control: keyNames(bound) }));
}
