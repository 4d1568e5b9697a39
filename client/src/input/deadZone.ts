/**
 * A joystick's deflection from raw gamepad axes, exactly as the server reads it
 * (`stimuli/interfaces/device_input.py`: `unit`, `radial_dead_zone`, `JoystickInput.deflection`).
 *
 * The stick's two axes share a *radial* dead zone: a deflection of magnitude at most the dead
 * zone reads as the centre; beyond it the magnitude rises continuously from 0 at the rim to 1
 * at full deflection, the direction kept (a per-axis dead zone would snap diagonals onto the
 * axes). A third axis, the twist, is a rotation of its own and gets the same dead zone alone.
 */

/** Signed zero -> 0, so that results compare and print as the server's do. */
function plain(v: number): number {
  return v === 0 ? 0 : v;
}

/** A raw axis value clipped to [-1, 1]; a non-finite one reads as the centre (0). */
export function unit(v: number): number {
  return Number.isFinite(v) ? Math.max(-1, Math.min(1, v)) : 0;
}

/**
 * `values` with a radial dead zone: all zero when their magnitude is at most `deadZone`,
 * beyond it rescaled to magnitude min(1, (|v| - deadZone) / (1 - deadZone)) in the same
 * direction.
 */
export function radialDeadZone(values: readonly number[], deadZone: number): number[] {
  const magnitude = Math.hypot(...values);
  if (magnitude <= deadZone) return values.map(() => 0);
  const scale = Math.min(1, (magnitude - deadZone) / (1 - deadZone)) / magnitude;
  return values.map((v) => plain(v * scale));
}

/** What `stickDeflection` needs of a `gamepad-joystick` spec. */
export interface StickSpec {
  /** Gamepad axis indices, in the order they drive the active mode's dimensions (2 or 3). */
  axes: readonly number[];
  /** Which joystick axes to negate; absent: the spec's default, the second (the Gamepad API's y). */
  invert?: readonly boolean[];
  /** Radial dead zone, a fraction of full deflection. */
  deadZone: number;
}

/** The spec's default inversion for `n` joystick axes: only the Gamepad API's y (`[false, true, false]`). */
export function defaultInvert(n: number): boolean[] {
  return [false, true, false].slice(0, n);
}

/**
 * The joystick's deflection, in joystick-axis order, from a message's gamepad `axes`
 * (= `JoystickInput.deflection`): each axis clipped by `unit` (missing axes read 0), negated
 * where `invert`, then the radial dead zone on the first two and, separately, on the twist.
 * `null` axes (no sample) read as the centre.
 */
export function stickDeflection(axes: readonly number[] | null, spec: StickSpec): number[] {
  if (axes === null) return spec.axes.map(() => 0);
  const invert = spec.invert ?? defaultInvert(spec.axes.length);
  const values = spec.axes.map((index, i) => {
    const raw = index < axes.length ? unit(axes[index] ?? 0) : 0;
    return plain(invert[i] === true ? -raw : raw);
  });
  const stick = radialDeadZone(values.slice(0, 2), spec.deadZone);
  const twist = radialDeadZone(values.slice(2), spec.deadZone);
  return [...stick, ...twist];
}
