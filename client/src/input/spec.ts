/**
 * A live trial's `input` spec as served (`stimuli/specs/input_device.py`), and its defaults.
 *
 * The server fills in every default before serving a spec, but the generated types keep some
 * keys optional; the accessors here fill in what is absent exactly as the server would, so the
 * client never guesses differently.
 */

import type { components } from "../api/schema";
import { buttonIndex, emulationKeys, INTERFACE_ACTIONS, type InterfaceName } from "./actions";
import { defaultInvert } from "./deadZone";
import { parseDirect, switchActions } from "./modes";

type Schemas = components["schemas"];
/** The session-level options every device has: how it is read does not depend on them. */
type Options = { useDeviceCheck?: boolean; showSignal?: boolean };
type Device<T> = Omit<T, keyof Options> & Options;

export type GamepadJoystick = Device<Schemas["GamepadJoystick"]>;
export type GamepadPressure = Device<Schemas["GamepadPressure"]>;
export type SwitchButtons = Device<Schemas["SwitchButtons"]>;
export type KeyboardDevice = Device<Schemas["KeyboardDevice"]>;
export type PressureThresholds = Schemas["PressureThresholds"];
export type PressureBand = Schemas["PressureBand"];

/** A trial's `input`: the assistive device and how its raw samples map. */
export type InputSpec = GamepadJoystick | GamepadPressure | SwitchButtons | KeyboardDevice;
/** The 1-D switch devices (d = 1). */
export type SwitchSpec = GamepadPressure | SwitchButtons | KeyboardDevice;

/** Whether `spec` is a 1-D switch device rather than the joystick. */
export function isSwitchSpec(spec: InputSpec): spec is SwitchSpec {
  return spec.device !== "gamepad-joystick";
}

/** The interface a switch device is (a pressure sensor is a sip-and-puff). */
export function interfaceOf(spec: SwitchSpec): InterfaceName {
  return spec.device === "gamepad-pressure" ? "sip-and-puff" : spec.interface;
}

/** The joystick's inversion per axis (default: only the second, the Gamepad API's y). */
export function stickInvert(spec: GamepadJoystick): boolean[] {
  return spec.invert ?? defaultInvert(spec.axes.length);
}

/** A switch device's keyboard stand-ins, key -> action (default: the interface's emulation keys). */
export function switchKeys(spec: SwitchSpec): Record<string, string> {
  return spec.keys ?? emulationKeys(interfaceOf(spec));
}

/** A button device's `"button:<k>"` -> action (default: Table 4.1's order on buttons 0, 1, ...). */
export function buttonMap(spec: SwitchButtons): Record<string, string> {
  if (spec.map) return spec.map;
  return Object.fromEntries(INTERFACE_ACTIONS[spec.interface].map((phi, k) => [`button:${k}`, phi]));
}

/** A button device's mapped buttons, button index -> action, in the map's order. */
export function buttonActions(spec: SwitchButtons): Map<number, string> {
  const out = new Map<number, string>();
  for (const [name, phi] of Object.entries(buttonMap(spec))) {
    const k = buttonIndex(name);
    if (k !== null) out.set(k, phi);
  }
  return out;
}

/**
 * The joystick's mode buttons, mode action -> button (default as the server lays them out:
 * `mode:<k>` on button k under direct switching, `mode_next` on 0 and `mode_prev` on 1 under
 * cyclic switching; none with a single mode).
 */
export function modeButtons(spec: GamepadJoystick, modeCount: number, paradigm: string): Record<string, number> {
  if (spec.modeButtons) return spec.modeButtons;
  const actions = switchActions(modeCount, paradigm);
  return Object.fromEntries(actions.map((action, i) => [action, parseDirect(action) ?? i]));
}
