export const BACKOFF_MAX_MS = 15_000;

/** Wait before retry number `attempt` (0-based): 1 s, 2 s, 4 s, 8 s, then 15 s each time. */
export function backoffDelayMs(attempt: number, baseMs = 1_000, maxMs = BACKOFF_MAX_MS): number {
  if (!Number.isFinite(attempt) || attempt < 0) return baseMs;
  const exp = Math.min(Math.floor(attempt), 30);
  return Math.min(baseMs * 2 ** exp, maxMs);
}

/** Whole seconds left until `deadline`, never below zero; shown in the retry banner. */
export function secondsLeft(deadline: number, now: number): number {
  return Math.max(0, Math.ceil((deadline - now) / 1000));
}

export interface RetryWait {
  /** 0-based number of the retry that is waited for. */
  attempt: number;
  delayMs: number;
  /** Date.now() value when the retry starts. */
  deadline: number;
  error: unknown;
}

export interface RetryOptions {
  isRetryable: (error: unknown) => boolean;
  /** Called with the wait before each retry, and with null once a try is started. */
  onWait?: (wait: RetryWait | null) => void;
  /** Resolves after `ms`, or earlier if the participant asked to retry now. */
  sleep: (ms: number) => Promise<void>;
  now?: () => number;
  delay?: (attempt: number) => number;
  /** Stops retrying (e.g. the component went away); the last error is thrown. */
  cancelled?: () => boolean;
}

/** Runs `fn` until it succeeds or fails with an error that is not retryable. */
export async function retryUntilAnswered<T>(fn: () => Promise<T>, options: RetryOptions): Promise<T> {
  const now = options.now ?? Date.now;
  const delay = options.delay ?? ((attempt: number) => backoffDelayMs(attempt));
  for (let attempt = 0; ; attempt += 1) {
    try {
      const result = await fn();
      options.onWait?.(null);
      return result;
    } catch (error) {
      if (!options.isRetryable(error) || options.cancelled?.()) {
        options.onWait?.(null);
        throw error;
      }
      const delayMs = delay(attempt);
      options.onWait?.({ attempt, delayMs, deadline: now() + delayMs, error });
      await options.sleep(delayMs);
      if (options.cancelled?.()) {
        options.onWait?.(null);
        throw error;
      }
      options.onWait?.(null);
    }
  }
}

/** A sleep that the "Retry now" button can cut short. */
export class WakeableSleep {
  private wake: (() => void) | null = null;

  readonly sleep = (ms: number): Promise<void> =>
    new Promise<void>((resolve) => {
      const timer = setTimeout(() => {
        this.wake = null;
        resolve();
      }, ms);
      this.wake = () => {
        clearTimeout(timer);
        this.wake = null;
        resolve();
      };
    });

  /** Ends the current wait at once; true if there was one. */
  wakeNow(): boolean {
    const wake = this.wake;
    if (!wake) return false;
    wake();
    return true;
  }
}
