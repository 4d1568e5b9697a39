/**
 * A sip-and-puff's pressure, read as the server reads it (`stimuli/interfaces/sip_and_puff.py`
 * `classify`, `stimuli/interfaces/device_input.py` `Breath`), plus `BreathOutcome`, the
 * action of a whole breath for prompted calibration trials.
 *
 * The signal is a signed pressure, positive for a puff, negative for a sip, in the gamepad
 * axis's unit (1 = full scale). Each direction has its bands of |p|: below `soft` neutral,
 * up to `softLimit` soft, up to `hard` the hysteresis band (it keeps the previous soft or hard
 * action of the same direction, and reads soft otherwise), from `hard` on hard.
 */

import { unit } from "./deadZone";

/** The interface-level actions of a sip-and-puff, and `"none"`. */
export type PressureAction = "none" | "soft_puff" | "soft_sip" | "hard_puff" | "hard_sip";

/** The magnitude thresholds of one direction: 0 < soft <= softLimit <= hard. */
export interface Bands {
  soft: number;
  softLimit: number;
  hard: number;
}

/** The bands of puffs (p > 0) and sips (p < 0), and the |p| below which a breath has ended. */
export interface Thresholds {
  puff: Bands;
  sip: Bands;
  release: number;
}

/** The spec's defaults: soft 0.1, soft limit 0.4, hard 0.6 both ways; release 0.05. */
export const DEFAULT_THRESHOLDS: Thresholds = Object.freeze({
  puff: Object.freeze({ soft: 0.1, softLimit: 0.4, hard: 0.6 }),
  sip: Object.freeze({ soft: 0.1, softLimit: 0.4, hard: 0.6 }),
  release: 0.05,
});

/** Whether `action` is a hard puff or a hard sip. */
export function isHard(action: string): action is "hard_puff" | "hard_sip" {
  return action === "hard_puff" || action === "hard_sip";
}

/** Whether `action` is a soft puff or a soft sip. */
export function isSoft(action: string): action is "soft_puff" | "soft_sip" {
  return action === "soft_puff" || action === "soft_sip";
}

/**
 * The action of one pressure sample given the `previous` one (= `sip_and_puff.classify`).
 * Throws a `RangeError` for a non-finite pressure, as the server does (`pressureOf` never
 * gives one).
 */
export function classifyPressure(p: number, t: Thresholds, previous: PressureAction): PressureAction {
  if (!Number.isFinite(p)) throw new RangeError(`pressure ${p} is not finite`);
  const puff = p >= 0;
  const bands = puff ? t.puff : t.sip;
  const soft: PressureAction = puff ? "soft_puff" : "soft_sip";
  const hard: PressureAction = puff ? "hard_puff" : "hard_sip";
  const magnitude = Math.abs(p);
  if (magnitude < bands.soft) return "none";
  if (magnitude < bands.softLimit) return soft;
  if (magnitude < bands.hard) return previous === soft || previous === hard ? previous : soft;
  return hard;
}

/**
 * The signed pressure on gamepad axis `axis` (negated if `invert`), clipped to [-1, 1] with a
 * non-finite value read as 0 (= `Breath.pressure`); `null` when the pad has no such axis.
 */
export function pressureOf(axes: readonly number[], axis: number, invert: boolean): number | null {
  if (axis < 0 || axis >= axes.length) return null;
  const p = unit(axes[axis] ?? 0);
  const signed = invert ? -p : p;
  return signed === 0 ? 0 : signed;
}

function checkRelease(t: Thresholds): void {
  if (!(t.release > 0 && t.release <= Math.min(t.puff.soft, t.sip.soft))) {
    throw new RangeError(`release ${t.release} must be in (0, the soft thresholds]`);
  }
}

/** One sample read by `BreathReader`: its band, and the action it measures. */
export interface BreathReading {
  /** The sample's band (with hysteresis); a held hard breath stays hard. */
  classified: PressureAction;
  /** What the live trial measures (phi_m): `classified`, except `"none"` after a breath's hard action until it ends. */
  measured: PressureAction;
}

/**
 * A stream of pressure samples as the server reads it, with one hard action per breath
 * (= `Breath.update`): a hard action is measured on its first hard sample; then nothing is
 * measured, not even the soft band on the way down, until |p| falls below `release`. The rise
 * of a hard breath reads soft for the samples it spends in the soft band.
 */
export class BreathReader {
  private state: PressureAction = "none";
  private armed = true;

  /** Throws a `RangeError` unless 0 < release <= both soft thresholds (as the server). */
  constructor(readonly thresholds: Thresholds = DEFAULT_THRESHOLDS) {
    checkRelease(thresholds);
  }

  /** The next sample's band and measured action. */
  update(p: number): BreathReading {
    const classified = classifyPressure(p, this.thresholds, this.state);
    this.state = classified;
    if (Math.abs(p) < this.thresholds.release) this.armed = true;
    if (isHard(classified)) {
      const fired = this.armed;
      this.armed = false;
      return { classified, measured: fired ? classified : "none" };
    }
    return { classified, measured: this.armed ? classified : "none" };
  }

  /** Forget the previous sample and any breath in progress. */
  reset(): void {
    this.state = "none";
    this.armed = true;
  }
}

/** Options of a `BreathOutcome`. */
export interface BreathOutcomeOptions {
  /** How long a breath must spend in the soft band to count as a soft action (ms, default 120). */
  minSoftMs?: number;
}

/** Default `BreathOutcomeOptions.minSoftMs`. */
export const DEFAULT_MIN_SOFT_MS = 120;

/**
 * The interface-level action of a whole breath, for prompted calibration trials (not live),
 * where a hard breath must not count as the soft action it passes on its way up.
 *
 * A breath runs from the first sample with |p| >= `release` to the next sample below it.
 * - Its first sample classified hard (`classifyPressure`, hysteresis included) returns
 *   `hard_*` at once, as the live trial would fire it; the rest of that breath returns null.
 * - A breath that never became hard returns its soft action when it ends, if it spent at least
 *   `minSoftMs` in the soft band (a sample's time lasts until the next sample). If it spent
 *   time in both soft bands without passing the release level (implausible at gamepad rates),
 *   the longer one counts.
 * - Anything else returns null: a brief brush of the soft band is breathing noise, and
 *   a breath that is still going may still become hard.
 *
 * The choice: a soft action is known only when the breath ends, so its response time is the
 * release, not the onset; in exchange a hard prompt answered by a hard breath is never scored
 * as the soft action it passes through. Non-increasing timestamps add no time.
 */
export class BreathOutcome {
  private state: PressureAction = "none";
  private inBreath = false;
  private done = false;
  private lastT: number | null = null;
  /** Time spent in each soft band during this breath; null: never reached. */
  private softMs: Record<"soft_puff" | "soft_sip", number | null> = { soft_puff: null, soft_sip: null };
  readonly minSoftMs: number;

  /** Throws a `RangeError` unless 0 < release <= both soft thresholds (as the server). */
  constructor(
    readonly thresholds: Thresholds = DEFAULT_THRESHOLDS,
    options: BreathOutcomeOptions = {},
  ) {
    checkRelease(thresholds);
    this.minSoftMs = options.minSoftMs ?? DEFAULT_MIN_SOFT_MS;
  }

  /**
   * The breath's action if sample `p` at time `tMs` settles it, else null. `tMs`: when the
   * sample's value began; from a pad, the time of its change (`SampleClock`), so repeated
   * polls of a steady value add nothing and the time in a band runs from its entry to its exit.
   */
  update(p: number, tMs: number): PressureAction | null {
    const previous = this.state;
    const classified = classifyPressure(p, this.thresholds, previous);
    this.state = classified;
    if (this.inBreath && this.lastT !== null && isSoft(previous)) {
      this.softMs[previous] = (this.softMs[previous] ?? 0) + Math.max(0, tMs - this.lastT);
    }
    this.lastT = tMs;
    if (isSoft(classified) && this.softMs[classified] === null) this.softMs[classified] = 0;
    if (Math.abs(p) < this.thresholds.release) {
      const outcome = this.inBreath && !this.done ? this.softOutcome() : null;
      this.endBreath();
      return outcome;
    }
    this.inBreath = true;
    if (this.done) return null;
    if (isHard(classified)) {
      this.done = true;
      return classified;
    }
    return null;
  }

  /** Forget any breath in progress. */
  reset(): void {
    this.state = "none";
    this.lastT = null;
    this.endBreath();
  }

  private softOutcome(): PressureAction | null {
    const { soft_puff: puff, soft_sip: sip } = this.softMs;
    const [action, ms]: [PressureAction, number | null] = (puff ?? -1) >= (sip ?? -1) ? ["soft_puff", puff] : ["soft_sip", sip];
    return ms !== null && ms >= this.minSoftMs ? action : null;
  }

  private endBreath(): void {
    this.inBreath = false;
    this.done = false;
    this.softMs = { soft_puff: null, soft_sip: null };
  }
}
