/**
 * Answers and continues from the participant's gamepad device (a sip-and-puff's pressure, or
 * switches as buttons), read by `SwitchActionReader` on every poll of the whole trial: a
 * breath is one action (a hard breath is the hard action, never the soft one it passes on
 * its way up), a button one action per press.
 *
 * The rule for device answers: an action counts only in an open window (a prompt shown, a
 * page ready to continue), and only if it began there. The window is armed when it opens
 * with the device at rest (pressure below the release level, no mapped button down), or as
 * soon as the device comes to rest while it is open; an action counts while armed, and one
 * action per window. So a breath or press begun in the blank before a prompt (or the tail of
 * the breath that answered the prompt before) answers nothing, even if it settles, or turns
 * hard, while the prompt is shown: the participant comes back to rest and breathes anew. The
 * gesture that woke the pad (the browser shows a pad only once it is used) never counts: the
 * device has not been seen at rest before it.
 *
 * Rest offset: as in live trials (`live/deviceFeed.ts`), a pressure sensor's resting value is
 * measured over its first `REST_FRAMES` polls within the neutral band and taken off every
 * later sample, so a sensor that rests a little off zero (above the release level) still
 * comes to rest and arms its windows.
 *
 * Samples: with a pressure device, the axis value (`Gamepad.axes[axis]` as the browser reports
 * it, not inverted, less the rest offset, as live trials send it) of every poll while a window
 * is open, the latest `MAX_SAMPLES`.
 */
import type { PadSnapshot, PadState } from "../../input/gamepad";
import { pressureOf } from "../../input/pressure";
import { RestOffset } from "../../input/restOffset";
import { REST_FRAMES, restLimit } from "../../live/deviceFeed";
import { buttonActions } from "../../input/spec";
import { SwitchActionReader, type SwitchActionOptions } from "../../input/switchActions";
import type { PadDevice } from "./spec";

/** Raw values a trial may carry for the log (the server's `MAX_SAMPLES`: 10 s at 60 Hz). */
export const MAX_SAMPLES = 600;

export class DeviceAnswers {
  private readonly reader: SwitchActionReader;
  private readonly buttons: readonly number[];
  private token: string | null = null;
  private listener: ((action: string) => void) | null = null;
  private armed = false;
  /** Whether the open window has had its action. */
  private used = false;
  /** Whether the last poll with a pad found the device at rest (none yet: not known to be). */
  private resting = false;
  private samples: number[] = [];
  private lastLevel = "none";
  private readonly rest: RestOffset | null;

  constructor(
    readonly spec: PadDevice,
    options: SwitchActionOptions = {},
  ) {
    this.reader = new SwitchActionReader(spec, options);
    this.buttons = spec.device === "buttons" ? [...buttonActions(spec).keys()] : [];
    this.rest = spec.device === "gamepad-pressure" ? new RestOffset([spec.axis], REST_FRAMES, restLimit(spec)) : null;
  }

  /**
   * Opens the window `token` (a new token: a new window, its samples from now on); `listener`
   * gets the action that counts in it. Opening the window that is open changes nothing.
   */
  open(token: string, listener: (action: string) => void): void {
    this.listener = listener;
    if (token === this.token) return;
    this.token = token;
    this.armed = this.resting;
    this.used = false;
    this.samples = [];
  }

  /** Closes the window `token` if it is the open one. */
  close(token: string): void {
    if (token !== this.token) return;
    this.token = null;
    this.listener = null;
  }

  /** Takes one poll at `tMs` (ms); returns the action that counted, if one did (after telling the listener). */
  poll(state: PadState, tMs: number): string | null {
    if (state.kind !== "connected") {
      this.reader.pad(null, tMs);
      this.rest?.reset();
      return null;
    }
    const pad = this.corrected(state.pad);
    const action = this.reader.pad(pad, tMs);
    this.lastLevel = this.reader.level(pad);
    if (this.token !== null) this.record(pad);
    const counts = this.token !== null && this.armed && !this.used;
    this.resting = this.atRest(pad);
    if (this.resting) this.armed = true;
    if (action === null || !counts) return null;
    this.used = true; // one action per window
    this.listener?.(action);
    return action;
  }

  /** The open window's samples so far (pressure only; undefined for buttons or none polled). */
  takeSamples(): number[] | undefined {
    return this.samples.length > 0 ? [...this.samples] : undefined;
  }

  /** What the device produces now (`SwitchActionReader.level`), for the live signal. */
  get level(): string {
    return this.lastLevel;
  }

  private corrected(pad: PadSnapshot): PadSnapshot {
    if (this.rest === null) return pad;
    this.rest.settle(pad.axes);
    return { ...pad, axes: this.rest.corrected(pad.axes) };
  }

  private record(pad: PadSnapshot): void {
    if (this.spec.device !== "gamepad-pressure") return;
    const raw = pad.axes[this.spec.axis];
    if (raw === undefined) return;
    this.samples.push(raw);
    if (this.samples.length > MAX_SAMPLES) this.samples.shift();
  }

  private atRest(pad: PadSnapshot): boolean {
    const spec = this.spec;
    if (spec.device === "gamepad-pressure") {
      const p = pressureOf(pad.axes, spec.axis, spec.invert);
      return p === null || Math.abs(p) < spec.thresholds.release;
    }
    return !this.buttons.some((k) => pad.buttons[k] === true);
  }
}
