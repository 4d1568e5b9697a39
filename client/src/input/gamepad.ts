/**
 * The Gamepad API, polled: which pad the participant uses and what it reports now.
 *
 * Browsers expose a gamepad to a page only after the participant presses one of its buttons
 * (Chrome and Firefox: "gamepad user gesture"), and a page sees every connected pad, so the
 * tracker waits for a pad that shows activity and then keeps to that one pad.
 */

/** The protocol's limits of one input message (`docs/live-protocol.md`, "Input devices"). */
export const MAX_AXES = 16;
export const MAX_BUTTONS = 32;
/** |axis| beyond which a pad counts as in use (a pressure adapter may have no buttons). */
export const ACTIVITY_AXIS = 0.5;

/** Where the pads come from: `navigator.getGamepads` in the browser, a fake in tests. */
export type GamepadSource = () => readonly (Gamepad | null)[];

/** Whether this browser has the Gamepad API. */
export function hasGamepadApi(): boolean {
  return typeof navigator !== "undefined" && typeof navigator.getGamepads === "function";
}

/**
 * The browser's pads (`navigator.getGamepads()`); `[]` without the Gamepad API or when the
 * page may not use it (a permissions policy makes `getGamepads` throw).
 */
export const browserGamepads: GamepadSource = () => {
  if (!hasGamepadApi()) return [];
  try {
    return [...navigator.getGamepads()];
  } catch {
    return [];
  }
};

/** One poll of one pad, as the client sends it. */
export interface PadSnapshot {
  /** `Gamepad.index`. */
  index: number;
  /** `Gamepad.id`: the device's name and USB ids as the browser reports them. */
  id: string;
  /** `Gamepad.mapping`: `"standard"` or `""`. */
  mapping: string;
  /** `Gamepad.axes`, at most `MAX_AXES`; a non-finite value as 0 (the server reads it so, and JSON has no NaN). */
  axes: number[];
  /** `Gamepad.buttons[i].pressed`, at most `MAX_BUTTONS`. */
  buttons: boolean[];
  /** `Gamepad.timestamp`. */
  timestamp: number;
}

/** What the tracker sees of the participant's pad. */
export type PadState =
  | { kind: "unsupported" }
  | { kind: "waiting" }
  | { kind: "lost"; id: string }
  | { kind: "connected"; pad: PadSnapshot };

/** A pad's current values, capped to the protocol's limits. */
export function snapshotOf(pad: Gamepad): PadSnapshot {
  return {
    index: pad.index,
    id: pad.id,
    mapping: pad.mapping,
    axes: Array.from(pad.axes.slice(0, MAX_AXES), (v) => (Number.isFinite(v) ? v : 0)),
    buttons: Array.from(pad.buttons.slice(0, MAX_BUTTONS), (b) => b.pressed),
    timestamp: pad.timestamp,
  };
}

/** Whether a pad shows the participant using it: a button pressed or an axis beyond 0.5. */
export function isActive(pad: Gamepad): boolean {
  return pad.buttons.some((b) => b.pressed) || pad.axes.some((v) => Math.abs(v) > ACTIVITY_AXIS);
}

function present(pad: Gamepad | null | undefined): pad is Gamepad {
  return pad !== null && pad !== undefined && pad.connected !== false;
}

/**
 * Follows the participant's pad across polls.
 *
 * `waiting` until some connected pad shows activity (`isActive`); then `connected` to that pad
 * (same index and id) while it is connected, whatever it reports; when it disappears, `lost`
 * until a pad shows activity again, which it then adopts (in the same poll if one does).
 * `unsupported` without the Gamepad API.
 */
export class GamepadTracker {
  private pad: { index: number; id: string } | null = null;
  private lostId: string | null = null;

  constructor(
    private readonly source: GamepadSource = browserGamepads,
    /** Whether the Gamepad API is there (default: a custom source always is; the browser's is asked at each poll). */
    private readonly support?: boolean,
  ) {}

  /** Whether this tracker can see pads at all. */
  get supported(): boolean {
    return this.support ?? (this.source !== browserGamepads || hasGamepadApi());
  }

  /** The participant's pad now. */
  poll(): PadState {
    if (!this.supported) return { kind: "unsupported" };
    const pads = this.source().filter(present);
    if (this.pad !== null) {
      const { index, id } = this.pad;
      const same = pads.find((p) => p.index === index && p.id === id);
      if (same) return { kind: "connected", pad: snapshotOf(same) };
      this.lostId = id;
      this.pad = null;
    }
    const active = pads.find(isActive);
    if (active) {
      this.pad = { index: active.index, id: active.id };
      this.lostId = null;
      return { kind: "connected", pad: snapshotOf(active) };
    }
    return this.lostId === null ? { kind: "waiting" } : { kind: "lost", id: this.lostId };
  }

  /** Forget the adopted pad: `waiting` again until a pad shows activity. */
  reset(): void {
    this.pad = null;
    this.lostId = null;
  }
}

/**
 * Whether two snapshots carry the same input (axes within `epsilon`, the same buttons), so
 * a caller sends only on change; two nulls are the same, a null and a snapshot are not. The
 * pad's index, id and timestamp are not compared.
 */
export function sameInput(a: PadSnapshot | null, b: PadSnapshot | null, epsilon = 1e-3): boolean {
  if (a === null || b === null) return a === b;
  if (a.axes.length !== b.axes.length || a.buttons.length !== b.buttons.length) return false;
  return (
    a.axes.every((v, i) => Math.abs(v - (b.axes[i] ?? Number.NaN)) <= epsilon) && a.buttons.every((pressed, i) => pressed === b.buttons[i])
  );
}

let pageWide: GamepadTracker | null = null;

/** The page's tracker: a pad the participant woke in one trial stays theirs in the next. */
export function pageTracker(): GamepadTracker {
  pageWide ??= new GamepadTracker();
  return pageWide;
}
