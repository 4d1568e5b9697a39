/**
 * Fake Gamepad API objects for tests: `fakePad` builds one `Gamepad`, `fakePads` a set of
 * slots that a test connects, changes and disconnects, with the `GamepadSource` to poll them
 * (`navigator.getGamepads()`'s shape: one slot per index, null where no pad is).
 */

import type { GamepadSource } from "./gamepad";

/** What a fake pad reports; every field has a default (a connected 4-axis, 16-button pad at rest). */
export interface FakePadInit {
  index?: number;
  id?: string;
  mapping?: GamepadMappingType;
  axes?: readonly number[];
  /** Per button: pressed (`true`/`false`) or an analog value (pressed when above 0.5). */
  buttons?: readonly (boolean | number)[];
  connected?: boolean;
  timestamp?: number;
}

/** The default id of a fake pad. */
export const FAKE_PAD_ID = "Fake pad (Vendor: 0000 Product: 0000)";

const noEffect = (): Promise<GamepadHapticsResult> => Promise.resolve("complete");
/** A vibration actuator that does nothing (`pulse` is @types/webxr's, through three's types). */
const noActuator = { playEffect: noEffect, reset: noEffect, pulse: () => Promise.resolve(true) };

function fakeButton(b: boolean | number): GamepadButton {
  const value = typeof b === "number" ? b : b ? 1 : 0;
  const pressed = typeof b === "number" ? b > 0.5 : b;
  return { pressed, touched: pressed, value };
}

/** One fake `Gamepad`, a frozen snapshot as browsers give them. */
export function fakePad(init: FakePadInit = {}): Gamepad {
  return Object.freeze({
    index: init.index ?? 0,
    id: init.id ?? FAKE_PAD_ID,
    mapping: init.mapping ?? "standard",
    axes: Object.freeze([...(init.axes ?? [0, 0, 0, 0])]),
    buttons: Object.freeze((init.buttons ?? new Array<boolean>(16).fill(false)).map(fakeButton)),
    connected: init.connected ?? true,
    timestamp: init.timestamp ?? 0,
    vibrationActuator: noActuator,
    // Declared by @types/webxr (through three's types); browsers without WebXR lack it.
    hapticActuators: Object.freeze([]),
  });
}

/** `n` buttons, those at `pressed` down. */
export function buttonsDown(n: number, ...pressed: number[]): boolean[] {
  return Array.from({ length: n }, (_, i) => pressed.includes(i));
}

/** Fake pad slots and their source. */
export interface FakePads {
  /** What `navigator.getGamepads()` would return now. */
  readonly source: GamepadSource;
  /** Put a pad in slot `init.index` (default: the first free slot), stamped `performance.now()` unless given; returns it. */
  connect(init?: FakePadInit): Gamepad;
  /**
   * Change the pad in slot `index`; returns it. As a browser stamps a pad's new data, its
   * timestamp becomes `performance.now()` (a fake clock's, under fake timers) unless given.
   */
  update(index: number, change: FakePadInit): Gamepad;
  /** Empty slot `index`. */
  disconnect(index: number): void;
}

/** `slots` empty pad slots (Chrome has 4). */
export function fakePads(slots = 4): FakePads {
  const pads: (Gamepad | null)[] = new Array<Gamepad | null>(slots).fill(null);
  const inits: (FakePadInit | null)[] = new Array<FakePadInit | null>(slots).fill(null);
  const place = (index: number, init: FakePadInit): Gamepad => {
    const pad = fakePad({ ...init, index });
    pads[index] = pad;
    inits[index] = { ...init, index };
    return pad;
  };
  return {
    source: () => [...pads],
    connect(init = {}) {
      const index = init.index ?? pads.indexOf(null);
      if (index < 0 || index >= slots) throw new RangeError("no free gamepad slot");
      return place(index, { timestamp: performance.now(), ...init });
    },
    update(index, change) {
      const current = inits[index];
      if (!current) throw new RangeError(`no pad in slot ${index}`);
      return place(index, { ...current, timestamp: performance.now(), ...change });
    },
    disconnect(index) {
      pads[index] = null;
      inits[index] = null;
    },
  };
}
