/**
 * When each polled sample of a pad happened, from the pad's own clock (`Gamepad.timestamp`)
 * where it has one, so that durations a participant produces (how long a breath stayed in
 * the soft band) do not depend on how often, or how late, the page polls.
 *
 * A browser stamps a pad's data when it changes (Chrome: when a new input report changes it),
 * in `performance.now()`'s timebase. A poll a frame or three after a change (a busy page, a
 * slow frame) still knows when the change happened: an edge (entering a band, a release)
 * carries its true time, and a steady hold keeps the time it began. Some pads report no
 * timestamp (0), and a pad's clock may stall while its values change; there the poll's own
 * time stands in.
 */

import { sameInput, type PadSnapshot } from "./gamepad";

/** Whether `stamp` is a usable `Gamepad.timestamp` (a browser without one reports 0). */
function usable(stamp: number): boolean {
  return Number.isFinite(stamp) && stamp > 0;
}

/**
 * The time (ms) of each sample of one pad, in the pad's timebase, never decreasing. For each
 * poll (`sample(pad, now)`, `now` the poll's `performance.now()`):
 * - a usable timestamp later than the last one seen: the sample's time is that timestamp;
 * - else, the same values as the last sample (`sameInput`, exactly): the last sample's time,
 *   so polls of a steady pad add no time;
 * - else (new values without a new timestamp): the last sample's time plus the poll time
 *   elapsed since that sample was first polled (the first sample: `now`).
 * Mixing the two clocks only through elapsed poll time keeps a duration right even if a pad's
 * timebase were not `performance.now()`'s.
 */
export class SampleClock {
  private last: { pad: PadSnapshot; t: number; polledAt: number; stamp: number } | null = null;

  /** The time of `pad`'s values, polled at `now` (ms). */
  sample(pad: PadSnapshot, now: number): number {
    const last = this.last;
    const stamp = usable(pad.timestamp) ? pad.timestamp : 0;
    let t: number;
    if (last === null) t = stamp > 0 ? stamp : now;
    else if (stamp > last.stamp) t = stamp;
    else if (sameInput(pad, last.pad, 0)) return last.t;
    else t = last.t + Math.max(0, now - last.polledAt);
    if (last !== null) t = Math.max(t, last.t);
    this.last = { pad, t, polledAt: now, stamp: Math.max(stamp, last?.stamp ?? 0) };
    return t;
  }

  /** Forget the pad (a new one, or the same after a reset, starts afresh). */
  reset(): void {
    this.last = null;
  }
}
