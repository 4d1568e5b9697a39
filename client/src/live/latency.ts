/**
 * Input-to-render latency: for each input `seq`, the time from sending it to the first drawn
 * frame whose newest snapshot has `ack >= seq` (the server applied that input in the state
 * on screen). Samples (ms) go to `window.__remotehriLatency` for the benchmark; `full`
 * samples (to the first frame drawn entirely from such a snapshot, after interpolation) to
 * `window.__remotehriLatencyFull`.
 */

declare global {
  interface Window {
    __remotehriLatency?: number[];
    __remotehriLatencyFull?: number[];
  }
}

/** At most this many inputs are waiting for their frame (older ones are dropped). */
const MAX_PENDING = 512;
/** At most this many samples are kept on window. */
const MAX_SAMPLES = 100_000;

export class LatencyTracker {
  private sent = new Map<number, number>();
  private sentFull = new Map<number, number>();

  constructor(
    private readonly samples: number[] = [],
    private readonly fullSamples: number[] = [],
  ) {}

  /** Input `seq` went out at `t` (performance.now()). */
  inputSent(seq: number, t: number): void {
    this.sent.set(seq, t);
    this.sentFull.set(seq, t);
    for (const map of [this.sent, this.sentFull]) {
      if (map.size > MAX_PENDING) {
        const oldest = map.keys().next().value;
        if (oldest !== undefined) map.delete(oldest);
      }
    }
  }

  /**
   * A frame was drawn at `t`: `ack` is the newest snapshot's ack among those drawn,
   * `fullAck` the ack of the oldest snapshot in the frame (everything older is gone from the picture).
   */
  frame(ack: number, fullAck: number, t: number): void {
    settle(this.sent, ack, t, this.samples);
    settle(this.sentFull, fullAck, t, this.fullSamples);
  }

  /** A new connection: inputs sent over the old one are never acknowledged. */
  reset(): void {
    this.sent.clear();
    this.sentFull.clear();
  }

  get pending(): number {
    return this.sent.size;
  }
}

function settle(map: Map<number, number>, ack: number, t: number, out: number[]): void {
  for (const [seq, sentAt] of map) {
    if (seq > ack) break; // sequence numbers go in increasing order
    map.delete(seq);
    if (out.length < MAX_SAMPLES) out.push(t - sentAt);
  }
}

/** The tracker whose samples land on `window` (a plain one outside a browser). */
export function windowLatencyTracker(): LatencyTracker {
  if (typeof window === "undefined") return new LatencyTracker();
  window.__remotehriLatency ??= [];
  window.__remotehriLatencyFull ??= [];
  return new LatencyTracker(window.__remotehriLatency, window.__remotehriLatencyFull);
}
