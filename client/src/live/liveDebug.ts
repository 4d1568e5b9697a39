import type { Turn } from "./turn";
import type { JsonObject, WorldEvent } from "./protocol";
import type { LiveStatus } from "./socket";

/** What the running live trial exposes on `window.__remotehriLive`, for the browser tests and the benchmark. */
export interface LiveDebug {
  trialIndex: number;
  status: LiveStatus["kind"];
  resumed: boolean;
  tick: number;
  t: number;
  ack: number;
  /** The `seq` of the newest input message sent (-1: none yet): once `ack` reaches it, a tick has applied it. */
  sent: number;
  scene: JsonObject | null;
  snapshot: JsonObject | null;
  events: WorldEvent[];
  done: boolean;
  success: boolean | null;
  /** The newest snapshot's `assistance` (shared-control trials), as sent. */
  assistance: JsonObject | null;
  /** The welcome's `assistance`: the shared-control back end's configuration. */
  assistanceConfig: JsonObject | null;
  /** Whose turn it is (chapter 6's turn taking); null without it. */
  turn: Turn | null;
}

declare global {
  interface Window {
    /** The running live trial, for the browser tests and the benchmark. */
    __remotehriLive?: LiveDebug;
  }
}

/** Updates `window.__remotehriLive` for trial `trialIndex`: a trial's first patch starts from the defaults, later ones keep what is there. */
export function publishLive(trialIndex: number, patch: Partial<LiveDebug>): void {
  if (typeof window === "undefined") return;
  const base = window.__remotehriLive?.trialIndex === trialIndex ? window.__remotehriLive : undefined;
  window.__remotehriLive = {
    trialIndex,
    status: "connecting",
    resumed: false,
    tick: 0,
    t: 0,
    ack: -1,
    sent: -1,
    scene: null,
    snapshot: null,
    events: [],
    done: false,
    success: null,
    assistance: null,
    assistanceConfig: null,
    turn: null,
    ...base,
    ...patch,
  };
}
