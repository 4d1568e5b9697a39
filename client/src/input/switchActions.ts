/**
 * Which interface-level action a participant produces on a 1-D switch device
 * (`gamepad-pressure`, `buttons`, `keys` specs), for calibration prompts (not live trials,
 * whose actions the server measures) and the live signal panel.
 */

import { actionLabel, NONE, normaliseKey } from "./actions";
import type { PadSnapshot } from "./gamepad";
import { BreathOutcome, classifyPressure, pressureOf, type PressureAction } from "./pressure";
import { SampleClock } from "./sampleClock";
import { buttonActions, switchKeys, type SwitchSpec } from "./spec";

export { actionLabel };

/** Options of a `SwitchActionReader`. */
export interface SwitchActionOptions {
  /** A soft breath's least time in the soft band to count (`BreathOutcome`, default 120 ms). */
  minSoftMs?: number;
}

/**
 * Reads a switch device's polls and key presses as interface-level actions.
 *
 * - `gamepad-pressure`: the pressure on `spec.axis` (negated if `spec.invert`) through a
 *   `BreathOutcome` with the spec's thresholds: one action per breath, a hard breath never
 *   counting as soft. Each sample is timed by the pad's own clock (`SampleClock`: the
 *   `Gamepad.timestamp` of its change, the poll's time where the pad has none), so how long a
 *   breath stayed soft does not depend on how promptly the page polled its start and end.
 * - `buttons`: a mapped button's press (its rising edge) gives its action once, however long
 *   it is held; of several pressed in the same poll, the first in the map's order. A poll
 *   without a pad (`null`) changes nothing, so a button still held when the pad comes back
 *   does not fire again (as the server freezes button states on stale input).
 * - every device: `key` reads the spec's keyboard stand-ins.
 */
export class SwitchActionReader {
  private readonly keys: Map<string, string>;
  private readonly buttons: Map<number, string>;
  private readonly down = new Map<number, boolean>();
  private readonly breath: BreathOutcome | null;
  private readonly clock = new SampleClock();
  private levelState: PressureAction = "none";

  constructor(
    readonly spec: SwitchSpec,
    options: SwitchActionOptions = {},
  ) {
    this.keys = new Map(Object.entries(switchKeys(spec)).map(([key, phi]) => [normaliseKey(key), phi]));
    this.buttons = spec.device === "buttons" ? buttonActions(spec) : new Map();
    this.breath =
      spec.device === "gamepad-pressure"
        ? new BreathOutcome(spec.thresholds, options.minSoftMs === undefined ? {} : { minSoftMs: options.minSoftMs })
        : null;
    this.reset();
  }

  /** The action one poll of the pad (polled at `tMs`, `performance.now()` ms) produces, or null. */
  pad(snapshot: PadSnapshot | null, tMs: number): string | null {
    if (snapshot === null) return null;
    const spec = this.spec;
    if (this.breath !== null && spec.device === "gamepad-pressure") {
      const p = pressureOf(snapshot.axes, spec.axis, spec.invert);
      return p === null ? null : this.breath.update(p, this.clock.sample(snapshot, tMs));
    }
    let fired: string | null = null;
    for (const [k, phi] of this.buttons) {
      const now = snapshot.buttons[k] === true;
      if (now && this.down.get(k) !== true && fired === null) fired = phi;
      this.down.set(k, now);
    }
    return fired;
  }

  /** The action of a pressed key (`KeyboardEvent.key`; a single character in either case), or null. */
  key(key: string): string | null {
    return this.keys.get(normaliseKey(key)) ?? null;
  }

  /**
   * What the device produces right now, for the live panel: a pressure's band (with
   * hysteresis, `classifyPressure`), else the first mapped button held, else the first of the
   * `held` keys that stands in for an action; `"none"` for nothing.
   */
  level(snapshot: PadSnapshot | null, held: Iterable<string> = []): string {
    const spec = this.spec;
    let device: string = NONE;
    if (snapshot !== null && spec.device === "gamepad-pressure") {
      const p = pressureOf(snapshot.axes, spec.axis, spec.invert);
      this.levelState = p === null ? "none" : classifyPressure(p, spec.thresholds, this.levelState);
      device = this.levelState;
    } else if (snapshot !== null) {
      for (const [k, phi] of this.buttons) {
        if (snapshot.buttons[k] === true) {
          device = phi;
          break;
        }
      }
    }
    if (device !== NONE) return device;
    for (const key of held) {
      const phi = this.key(key);
      if (phi !== null) return phi;
    }
    return NONE;
  }

  /** Forget breaths, button states, the pressure band and the pad's clock. */
  reset(): void {
    this.breath?.reset();
    this.clock.reset();
    this.levelState = "none";
    for (const k of this.buttons.keys()) this.down.set(k, false);
  }
}
