/**
 * The resting offset of analog axes, measured at the start and taken off every later sample
 * (`docs/live-protocol.md`: the client sends `axes` "after the client's rest-offset
 * correction"). A worn stick or a pressure sensor drifts off zero at rest; the server's dead
 * zone and neutral band absorb some of it, this the rest.
 */

function finite(v: number | undefined): v is number {
  return v !== undefined && Number.isFinite(v);
}

/**
 * Captures each axis's resting value over the first `frames` samples, then corrects samples.
 *
 * An axis whose capture sees |v| > `limit` is being pushed (or breathed into) already, not
 * resting: it keeps offset 0, and `pushed()` says so, so the caller can ask the participant to
 * let go and `reset()`. Until the capture is `ready`, every offset is 0.
 */
export class RestOffset {
  private count = 0;
  private sums: number[];
  private samples: number[];
  private wasPushed: boolean[];

  constructor(
    readonly indices: readonly number[],
    readonly frames = 8,
    readonly limit = 0.25,
  ) {
    this.sums = indices.map(() => 0);
    this.samples = indices.map(() => 0);
    this.wasPushed = indices.map(() => false);
  }

  /** Whether the capture has seen its `frames` samples. */
  get ready(): boolean {
    return this.count >= this.frames;
  }

  /** Take one sample into the capture (ignored once `ready`); returns `ready`. */
  feed(axes: readonly number[]): boolean {
    if (this.ready) return true;
    this.count += 1;
    this.indices.forEach((index, i) => {
      const v = axes[index];
      if (!finite(v)) return;
      if (Math.abs(v) > this.limit) this.wasPushed[i] = true;
      this.sums[i] = (this.sums[i] ?? 0) + v;
      this.samples[i] = (this.samples[i] ?? 0) + 1;
    });
    return this.ready;
  }

  /**
   * Takes `axes` into the capture if the device is at rest (`still`, and every one of `indices`
   * within `limit`), else starts the capture again: the offset is measured over `frames`
   * resting samples in a row, never over a push. Ignored once `ready`; returns `ready`.
   */
  settle(axes: readonly number[], still = true): boolean {
    if (this.ready) return true;
    if (still && this.indices.every((i) => Math.abs(axes[i] ?? 0) <= this.limit)) return this.feed(axes);
    this.reset();
    return false;
  }

  /** `axes` corrected once `ready` (`apply`), as they are until then. */
  corrected(axes: readonly number[]): number[] {
    return this.ready ? this.apply(axes) : [...axes];
  }

  /** The offset of each of `indices` (0 before `ready`, for a pushed axis and for one never seen). */
  offsets(): number[] {
    return this.indices.map((_, i) => {
      const n = this.samples[i] ?? 0;
      if (!this.ready || this.wasPushed[i] === true || n === 0) return 0;
      const mean = (this.sums[i] ?? 0) / n;
      return mean === 0 ? 0 : mean;
    });
  }

  /** Which of `indices` were already deflected beyond `limit` during the capture. */
  pushed(): boolean[] {
    return [...this.wasPushed];
  }

  /**
   * `axes` with the offsets taken off at `indices` and rescaled so that full deflection still
   * reaches ±1 on each side: (v − o) / (1 − o) above the offset, (v − o) / (1 + o) below,
   * clipped to [−1, 1]. Other axes, and non-finite values, are passed through unchanged.
   */
  apply(axes: readonly number[]): number[] {
    const out = [...axes];
    const offsets = this.offsets();
    const done = new Set<number>();
    this.indices.forEach((index, i) => {
      const v = out[index];
      if (done.has(index) || !finite(v)) return;
      done.add(index);
      const o = offsets[i] ?? 0;
      const scaled = v > o ? (v - o) / (1 - o) : v < o ? (v - o) / (1 + o) : 0;
      out[index] = Math.max(-1, Math.min(1, scaled));
    });
    return out;
  }

  /** Start a new capture. */
  reset(): void {
    this.count = 0;
    this.sums = this.indices.map(() => 0);
    this.samples = this.indices.map(() => 0);
    this.wasPushed = this.indices.map(() => false);
  }
}
