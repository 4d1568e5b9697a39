import { CloseCode } from "./protocol";

/** What a closed live-trial connection means for the page. */
export type CloseOutcome =
  /** The trial finished (`done` came, or the server closed normally): move on. */
  | "finished"
  /** Bad or unknown session credentials: the session cannot go on in this page. */
  | "unauthorized"
  /** This is not the session's current live trial (already finished, or elsewhere): re-read the session. */
  | "not_current"
  /** Another window (or tab) took the trial over. */
  | "replaced"
  /** 1011 after an `error`: the trial (or the server's loop) failed; retrying would meet the same failure. */
  | "failed"
  /** Anything else (network loss, server restart, a refused message): reconnect, the server resumes. */
  | "reconnect";

/** `errorReceived`: an `error` message came on this connection before the close. */
export function closeOutcome(code: number, doneReceived: boolean, errorReceived = false): CloseOutcome {
  if (doneReceived) return "finished";
  switch (code) {
    case CloseCode.INTERNAL_ERROR:
      return errorReceived ? "failed" : "reconnect";
    case CloseCode.NORMAL:
      return "finished";
    case CloseCode.UNAUTHORIZED:
      return "unauthorized";
    case CloseCode.NOT_CURRENT:
      return "not_current";
    case CloseCode.REPLACED:
      return "replaced";
    default:
      return "reconnect";
  }
}

export const RECONNECT_BASE_MS = 250;
export const RECONNECT_MAX_MS = 5_000;

/**
 * Wait before reconnect attempt `attempt` (0-based): 250 ms, 500 ms, 1 s, 2 s, 4 s, then 5 s,
 * each spread by ±`jitter` (a fraction; `random` in [0, 1)) so that many participants of a
 * restarted server do not all come back in the same instant.
 */
export function reconnectDelayMs(attempt: number, random: () => number = Math.random, jitter = 0.2): number {
  const n = Number.isFinite(attempt) && attempt > 0 ? Math.min(Math.floor(attempt), 30) : 0;
  const base = Math.min(RECONNECT_BASE_MS * 2 ** n, RECONNECT_MAX_MS);
  const spread = 1 + jitter * (2 * random() - 1);
  return Math.round(base * spread);
}

/**
 * Reconnect tries after abnormal closes before the page gives up and asks the participant to
 * reload (or contact the researcher): with the backoff above, about 23 s of trying, which
 * rides out a short network loss or a server restart, not a deterministic failure.
 */
export const MAX_RECONNECT_TRIES = 8;
/**
 * A connection counts as recovered (its tries start over) only once it has run this long after
 * its `welcome`: a trial that is welcomed and then dropped every time still runs out of tries.
 */
export const STABLE_CONNECTION_MS = 5_000;

/** After this long without a `welcome`, a connection attempt is given up and retried. */
export const CONNECT_TIMEOUT_MS = 10_000;
