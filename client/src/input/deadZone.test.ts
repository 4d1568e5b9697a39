import { describe, expect, it } from "vitest";
import { defaultInvert, radialDeadZone, stickDeflection, unit } from "./deadZone";

// Hand-derived from device_input.py: magnitude m = hypot(v); m <= dz -> 0; else the vector
// scaled to min(1, (m - dz) / (1 - dz)).
const rescaled = (m: number, dz: number) => Math.min(1, (m - dz) / (1 - dz));

describe("unit", () => {
  it("clips to [-1, 1] and reads a non-finite value as the centre", () => {
    expect(unit(0.3)).toBe(0.3);
    expect(unit(1.5)).toBe(1);
    expect(unit(-2)).toBe(-1);
    expect(unit(Number.NaN)).toBe(0);
    expect(unit(Number.POSITIVE_INFINITY)).toBe(0);
    expect(unit(Number.NEGATIVE_INFINITY)).toBe(0);
  });
});

describe("radialDeadZone", () => {
  it("rescales the magnitude beyond the dead zone and keeps the direction", () => {
    // (0.3, 0.4): magnitude 0.5 -> (0.5 - 0.15) / 0.85 = 0.41176..., direction (0.6, 0.8).
    const [x = 0, y = 0] = radialDeadZone([0.3, 0.4], 0.15);
    const m = 0.35 / 0.85;
    expect(Math.hypot(x, y)).toBeCloseTo(m, 12);
    expect(x).toBeCloseTo(0.6 * m, 12); // 0.247058...
    expect(y).toBeCloseTo(0.8 * m, 12); // 0.329411...
    expect(x).toBeCloseTo(0.24705882352941178, 12);
  });

  it("reads a deflection within the dead zone as the centre", () => {
    expect(radialDeadZone([0.06, 0.08], 0.15)).toEqual([0, 0]); // magnitude 0.1
    expect(radialDeadZone([0.15, 0], 0.15)).toEqual([0, 0]); // on the rim
    expect(radialDeadZone([0, 0], 0)).toEqual([0, 0]);
  });

  it("is radial, not per axis: a diagonal is not snapped onto an axis", () => {
    // Per axis, (0.12, 0.12) would read (0, 0); radially its magnitude 0.1697 is beyond 0.15.
    const [x = 0, y = 0] = radialDeadZone([0.12, 0.12], 0.15);
    expect(x).toBeGreaterThan(0);
    expect(x).toBeCloseTo(y, 12);
    expect(Math.hypot(x, y)).toBeCloseTo(rescaled(Math.hypot(0.12, 0.12), 0.15), 12);
  });

  it("caps the magnitude at 1 (a square gamepad's corner)", () => {
    const [x = 0, y = 0] = radialDeadZone([1, 1], 0.15);
    expect(x).toBeCloseTo(Math.SQRT1_2, 12);
    expect(y).toBeCloseTo(Math.SQRT1_2, 12);
  });

  it("works in one dimension (the twist) and with no dead zone", () => {
    expect(radialDeadZone([-0.5], 0.15)[0]).toBeCloseTo(-0.35 / 0.85, 12);
    expect(radialDeadZone([0.3, -0.2], 0)).toEqual([0.3, -0.2]);
    expect(radialDeadZone([], 0.15)).toEqual([]);
  });
});

describe("stickDeflection", () => {
  const spec = { axes: [0, 1], invert: [false, true], deadZone: 0.15 };

  it("inverts, then applies the radial dead zone (= JoystickInput.deflection)", () => {
    // raw (0.3, -0.4) -> inverted y (0.3, 0.4) -> magnitude 0.5 -> 0.35 / 0.85.
    const [x = 0, y = 0] = stickDeflection([0.3, -0.4, 0.9, 0.9], spec);
    expect(x).toBeCloseTo(0.6 * (0.35 / 0.85), 12);
    expect(y).toBeCloseTo(0.8 * (0.35 / 0.85), 12);
  });

  it("reads no sample as the centre, and missing or non-finite axes as 0", () => {
    expect(stickDeflection(null, spec)).toEqual([0, 0]);
    expect(stickDeflection(null, { axes: [0, 1, 2], deadZone: 0.15 })).toEqual([0, 0, 0]);
    const [x = 0, y] = stickDeflection([0.5], spec);
    expect(x).toBeCloseTo(0.35 / 0.85, 12);
    expect(y).toBe(0);
    expect(stickDeflection([Number.NaN, 0.5], spec)[1]).toBeCloseTo(-0.35 / 0.85, 12);
  });

  it("clips raw values before the dead zone", () => {
    expect(stickDeflection([3, 0], spec)).toEqual([1, 0]);
  });

  it("gives the twist its own dead zone", () => {
    const twisty = { axes: [0, 1, 2], invert: [false, true, false], deadZone: 0.15 };
    // Stick magnitude 0.1 (inside) stays 0 although the twist is far out; twist 0.9 -> 0.75 / 0.85.
    const [x, y, t = 0] = stickDeflection([0.06, -0.08, 0.9], twisty);
    expect([x, y]).toEqual([0, 0]);
    expect(t).toBeCloseTo(0.75 / 0.85, 12);
    // A small twist is zero even while the stick is pushed fully.
    expect(stickDeflection([1, 0, 0.1], twisty)).toEqual([1, 0, 0]);
  });

  it("reads the spec's gamepad axes in joystick-axis order", () => {
    const [x = 0, y = 0] = stickDeflection([0.9, 0.9, 0, -1], { axes: [3, 2], invert: [false, false], deadZone: 0.15 });
    expect(x).toBeCloseTo(-1, 12);
    expect(y).toBe(0);
  });

  it("defaults the inversion to the spec's: only the second axis", () => {
    expect(defaultInvert(2)).toEqual([false, true]);
    expect(defaultInvert(3)).toEqual([false, true, false]);
    expect(stickDeflection([0, 1], { axes: [0, 1], deadZone: 0.15 })).toEqual([0, -1]);
  });
});
