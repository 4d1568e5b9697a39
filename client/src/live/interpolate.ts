/**
 * Snapshot interpolation: the world is drawn a little in the past, between the two snapshots
 * that bracket the render time, so motion is smooth whatever the display's refresh rate.
 *
 * Server time (a snapshot's `t`, seconds) is mapped to local time (performance.now(), ms)
 * by an offset estimated from arrivals: the smallest `arrival - t` seen is the least delayed
 * delivery; later arrivals only pull it up slowly (clock drift), so network jitter does not
 * shake the picture. The render time is one tick behind the newest estimate: normally the
 * frame lies between the last two snapshots.
 */

export interface Timed<S> {
  /** Trial time of the snapshot, seconds. */
  t: number;
  tick: number;
  ack: number;
  snapshot: S;
  /** performance.now() when it arrived (ms). */
  arrivedAt: number;
}

export interface Sample<S> {
  prev: Timed<S>;
  next: Timed<S>;
  /** 0 at `prev`, 1 at `next`. */
  alpha: number;
}

const KEEP = 8;
/** How fast (ms per ms) the offset estimate follows arrivals that come later than it (drift). */
const DRIFT_PER_MS = 0.01;
/** Arrivals this much later (ms) than the estimate re-synchronise it at once (a stall, a resume). */
const RESYNC_MS = 150;

export class SnapshotBuffer<S> {
  private items: Timed<S>[] = [];
  private offset: number | null = null;
  private lastArrival = 0;

  /** `delayS`: how far behind the newest snapshot frames are drawn (one tick). */
  constructor(private delayS: number) {}

  setDelay(delayS: number): void {
    this.delayS = delayS;
  }

  /** Forget everything (a new connection: trial time may jump). */
  reset(): void {
    this.items = [];
    this.offset = null;
  }

  get size(): number {
    return this.items.length;
  }

  latest(): Timed<S> | null {
    return this.items[this.items.length - 1] ?? null;
  }

  push(item: Timed<S>): void {
    const last = this.latest();
    if (last && item.t < last.t) {
      // Time went backwards (a resumed trial): start over from this one.
      this.reset();
    } else if (last && item.t === last.t) {
      this.items[this.items.length - 1] = item;
      return;
    }
    this.items.push(item);
    if (this.items.length > KEEP) this.items.splice(0, this.items.length - KEEP);
    const observed = item.arrivedAt - item.t * 1000;
    if (this.offset === null || observed < this.offset || observed - this.offset > RESYNC_MS) {
      this.offset = observed;
    } else {
      const elapsed = Math.max(0, item.arrivedAt - this.lastArrival);
      this.offset = Math.min(observed, this.offset + elapsed * DRIFT_PER_MS);
    }
    this.lastArrival = item.arrivedAt;
  }

  /** The trial time (s) drawn at local time `now` (ms). */
  renderTime(now: number): number | null {
    if (this.offset === null) return null;
    return (now - this.offset) / 1000 - this.delayS;
  }

  /** The two snapshots around the render time of `now`, and where between them it lies. */
  sample(now: number): Sample<S> | null {
    const items = this.items;
    const last = items[items.length - 1];
    if (!last) return null;
    const first = items[0] as Timed<S>;
    const at = this.renderTime(now) ?? last.t;
    if (items.length === 1 || at >= last.t) return { prev: last, next: last, alpha: 1 };
    if (at <= first.t) return { prev: first, next: first, alpha: 1 };
    for (let i = items.length - 1; i > 0; i -= 1) {
      const prev = items[i - 1] as Timed<S>;
      const next = items[i] as Timed<S>;
      if (at >= prev.t) {
        const span = next.t - prev.t;
        return { prev, next, alpha: span > 0 ? clamp01((at - prev.t) / span) : 1 };
      }
    }
    return { prev: first, next: first, alpha: 1 };
  }
}

export function clamp01(x: number): number {
  return Math.min(Math.max(x, 0), 1);
}

export function lerp(a: number, b: number, alpha: number): number {
  return a + (b - a) * alpha;
}

/** Interpolates an angle (radians) along the shorter way round. */
export function lerpAngle(a: number, b: number, alpha: number): number {
  const d = Math.atan2(Math.sin(b - a), Math.cos(b - a));
  return a + d * alpha;
}

/** Interpolates an angle in degrees along the shorter way round. */
export function lerpDegrees(a: number, b: number, alpha: number): number {
  const d = ((((b - a) % 360) + 540) % 360) - 180;
  return a + d * alpha;
}

/**
 * Interpolates a grid position; a jump further than `maxStep` cells (a wrap-around from one
 * edge to the other) is not drawn as a slide across the grid but snaps.
 */
export function lerpCell(a: number, b: number, alpha: number, maxStep = 1.5): number {
  return Math.abs(b - a) > maxStep ? (alpha < 0.5 ? a : b) : lerp(a, b, alpha);
}
