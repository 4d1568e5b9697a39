/**
 * What a live trial's gamepad adds to its input messages (docs/live-protocol.md, "Input
 * devices"): the pad's axes, rest-corrected, and its buttons. The server owns their meaning
 * (dead zone, pressure bands, mode buttons); the client only decides when the pad is usable.
 *
 * A pad is usable once it has been seen at rest: every analog axis the trial reads within
 * `restLimit` (a stick: `REST_LIMIT`; a pressure sensor: its neutral band, below both soft
 * thresholds, so a soft breath is never taken for rest) and none of its buttons down for `REST_FRAMES` polls in a row. Until then nothing of the
 * pad is sent, so the gesture that woke the pad (browsers show a pad only after a press; a
 * pressure adapter without buttons after a breath) and a button still held from the last trial
 * do not reach the robot as a mode switch. The resting values of those polls are the rest
 * offset taken off every later sample.
 */
import { sameInput, type PadSnapshot, type PadState } from "../input/gamepad";
import { RestOffset } from "../input/restOffset";
import { buttonActions, type InputSpec } from "../input/spec";

/** Polls the pad must rest for before it drives the robot (about 130 ms at 60 Hz). */
export const REST_FRAMES = 8;
/** |axis| below which a stick's axis counts as resting. */
export const REST_LIMIT = 0.25;

/** |axis| below which the analog axes of `spec` count as resting. */
export function restLimit(spec: InputSpec): number {
  if (spec.device === "gamepad-pressure") return Math.min(spec.thresholds.puff.soft, spec.thresholds.sip.soft);
  return REST_LIMIT;
}

/** `waiting`/`lost`/`unsupported`: as the tracker says; `settling`: connected, waiting for rest; `live`: sent. */
export type FeedPhase = "unsupported" | "waiting" | "lost" | "settling" | "live";

/** Whether the device is read through the Gamepad API (a `keys` device is the keyboard's). */
export function readsGamepad(spec: InputSpec | null): spec is Exclude<InputSpec, { device: "keys" }> {
  return spec !== null && spec.device !== "keys";
}

/** The gamepad buttons the server reads for `spec` (the served spec has every default filled in). */
export function readButtons(spec: InputSpec): number[] {
  if (spec.device === "gamepad-joystick") return Object.values(spec.modeButtons ?? {});
  if (spec.device === "buttons") return [...buttonActions(spec).keys()];
  return [];
}

/** The gamepad axes the server reads for `spec`: the joystick's, the pressure axis, none for buttons. */
export function analogAxes(spec: InputSpec): number[] {
  if (spec.device === "gamepad-joystick") return [...spec.axes];
  if (spec.device === "gamepad-pressure") return [spec.axis];
  return [];
}

export class DeviceFeed {
  private readonly offset: RestOffset;
  private readonly axes: readonly number[];
  private readonly buttons: readonly number[];
  private current: PadSnapshot | null = null;
  private sent: PadSnapshot | null = null;
  private state: FeedPhase = "waiting";
  private polled: PadState = { kind: "waiting" };
  private changes = 0;

  constructor(readonly spec: InputSpec) {
    this.axes = analogAxes(spec);
    this.buttons = readButtons(spec);
    this.offset = new RestOffset(this.axes, REST_FRAMES, restLimit(spec));
  }

  get phase(): FeedPhase {
    return this.state;
  }

  /** Takes one poll of the tracker; true when the device fields to send have changed. */
  poll(state: PadState): boolean {
    const before = { phase: this.state, current: this.current };
    const changed = this.take(state);
    this.polled = state;
    if (before.phase !== this.state || !sameInput(before.current, this.current)) this.changes += 1;
    return changed;
  }

  /** What the signal panel shows, and a counter that moves whenever it changes. */
  view(): { version: number; phase: FeedPhase; state: PadState } {
    const state = this.polled.kind === "connected" && this.current ? { kind: "connected" as const, pad: this.current } : this.polled;
    return { version: this.changes, phase: this.state, state };
  }

  private take(state: PadState): boolean {
    if (state.kind !== "connected") {
      this.state = state.kind;
      this.current = null;
      this.offset.reset();
      return this.sent !== null;
    }
    const { pad } = state;
    if (!this.offset.settle(pad.axes, !this.buttons.some((b) => pad.buttons[b] === true))) {
      this.state = "settling";
      this.current = null;
      return this.sent !== null;
    }
    this.state = "live";
    this.current = { ...pad, axes: this.offset.apply(pad.axes) };
    return !sameInput(this.current, this.sent);
  }

  /** The device fields of the next input message: nothing while the pad is not live. */
  fields(): { axes?: number[]; buttons?: boolean[] } {
    return this.current ? { axes: this.current.axes, buttons: this.current.buttons } : {};
  }

  /** The fields of `fields()` went out. */
  markSent(): void {
    this.sent = this.current;
  }

  /** A new connection (welcome): the server starts its device state afresh, so does the feed. */
  restart(): void {
    this.offset.reset();
    this.current = null;
    this.sent = null;
    if (this.state === "live") this.state = "settling";
    this.changes += 1;
  }
}
