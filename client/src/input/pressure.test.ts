import { describe, expect, it } from "vitest";
import {
  BreathOutcome,
  BreathReader,
  classifyPressure,
  DEFAULT_THRESHOLDS,
  pressureOf,
  type PressureAction,
  type Thresholds,
} from "./pressure";

const T = DEFAULT_THRESHOLDS;
/** The docs' example: a weaker sip. */
const ASYMMETRIC: Thresholds = {
  puff: { soft: 0.1, softLimit: 0.4, hard: 0.6 },
  sip: { soft: 0.08, softLimit: 0.3, hard: 0.5 },
  release: 0.05,
};

/** Classify a series as `SipPuffClassifier.classify_series` does. */
function series(ps: number[], t: Thresholds = T): PressureAction[] {
  let previous: PressureAction = "none";
  return ps.map((p) => (previous = classifyPressure(p, t, previous)));
}

describe("classifyPressure (= sip_and_puff.classify)", () => {
  it("has the defaults of the spec", () => {
    expect(T).toEqual({ puff: { soft: 0.1, softLimit: 0.4, hard: 0.6 }, sip: { soft: 0.1, softLimit: 0.4, hard: 0.6 }, release: 0.05 });
  });

  it("reads the bands of each direction", () => {
    expect(classifyPressure(0, T, "none")).toBe("none");
    expect(classifyPressure(0.099, T, "none")).toBe("none");
    expect(classifyPressure(0.1, T, "none")).toBe("soft_puff");
    expect(classifyPressure(0.399, T, "hard_puff")).toBe("soft_puff");
    expect(classifyPressure(0.6, T, "none")).toBe("hard_puff");
    expect(classifyPressure(1, T, "none")).toBe("hard_puff");
    expect(classifyPressure(-0.1, T, "none")).toBe("soft_sip");
    expect(classifyPressure(-0.6, T, "none")).toBe("hard_sip");
    expect(classifyPressure(-0.05, T, "hard_sip")).toBe("none");
  });

  it("keeps the same direction's previous action in the hysteresis band, else reads soft", () => {
    expect(series([0.3, 0.5])).toEqual(["soft_puff", "soft_puff"]);
    expect(series([0.7, 0.5])).toEqual(["hard_puff", "hard_puff"]);
    expect(series([0.7, -0.5])).toEqual(["hard_puff", "soft_sip"]);
    expect(series([-0.7, -0.45, -0.39, -0.45])).toEqual(["hard_sip", "hard_sip", "soft_sip", "soft_sip"]);
    expect(classifyPressure(0.5, T, "none")).toBe("soft_puff");
    expect(classifyPressure(0.5, T, "soft_sip")).toBe("soft_puff");
    expect(classifyPressure(0.4, T, "hard_puff")).toBe("hard_puff"); // softLimit is in the band
  });

  it("uses each direction's own bands", () => {
    expect(classifyPressure(-0.09, ASYMMETRIC, "none")).toBe("soft_sip");
    expect(classifyPressure(0.09, ASYMMETRIC, "none")).toBe("none");
    expect(classifyPressure(-0.5, ASYMMETRIC, "none")).toBe("hard_sip");
    expect(classifyPressure(0.5, ASYMMETRIC, "none")).toBe("soft_puff");
    expect(classifyPressure(-0.35, ASYMMETRIC, "hard_sip")).toBe("hard_sip");
  });

  it("refuses a non-finite pressure, as the server does", () => {
    expect(() => classifyPressure(Number.NaN, T, "none")).toThrow(RangeError);
  });
});

describe("pressureOf (= Breath.pressure)", () => {
  it("reads the axis, negated if inverted, clipped", () => {
    expect(pressureOf([0.2, -0.3], 1, false)).toBe(-0.3);
    expect(pressureOf([0.2, -0.3], 1, true)).toBe(0.3);
    expect(pressureOf([1.7], 0, false)).toBe(1);
    expect(pressureOf([Number.NaN], 0, true)).toBe(0);
    expect(Object.is(pressureOf([0], 0, true), 0)).toBe(true); // not -0
  });

  it("is null when the pad has no such axis", () => {
    expect(pressureOf([0.2, -0.3], 2, false)).toBeNull();
    expect(pressureOf([], 0, false)).toBeNull();
  });
});

describe("BreathReader (= Breath.update)", () => {
  it("measures one hard action per breath, nothing until the pressure falls below release", () => {
    const reader = new BreathReader();
    const ps = [0, 0.2, 0.5, 0.7, 0.8, 0.5, 0.2, 0.06, 0.7, 0.02, 0.7];
    const out = ps.map((p) => reader.update(p));
    expect(out.map((r) => r.classified)).toEqual([
      "none",
      "soft_puff",
      "soft_puff",
      "hard_puff",
      "hard_puff",
      "hard_puff",
      "soft_puff",
      "none",
      "hard_puff",
      "none",
      "hard_puff",
    ]);
    expect(out.map((r) => r.measured)).toEqual([
      // 0.06 is above release (0.05): the breath goes on, so the next 0.7 is not a new hard puff.
      "none",
      "soft_puff",
      "soft_puff",
      "hard_puff",
      "none",
      "none",
      "none",
      "none",
      "none",
      "none",
      "hard_puff",
    ]);
  });

  it("does not re-arm when a hard puff turns into a sip without a release", () => {
    const reader = new BreathReader();
    expect(reader.update(0.7).measured).toBe("hard_puff");
    expect(reader.update(-0.7)).toEqual({ classified: "hard_sip", measured: "none" });
    expect(reader.update(-0.01).measured).toBe("none");
    expect(reader.update(-0.7).measured).toBe("hard_sip");
  });

  it("forgets the breath on reset", () => {
    const reader = new BreathReader();
    reader.update(0.7);
    reader.reset();
    expect(reader.update(0.5)).toEqual({ classified: "soft_puff", measured: "soft_puff" });
  });

  it("refuses a release above the soft thresholds, as the server does", () => {
    expect(() => new BreathReader({ ...T, release: 0.2 })).toThrow(RangeError);
    expect(() => new BreathReader({ ...T, release: 0 })).toThrow(RangeError);
    expect(() => new BreathReader({ ...ASYMMETRIC, release: 0.09 })).toThrow(RangeError); // sip soft 0.08
  });
});

/** Feed `[t, p]` samples; the non-null outcomes with their times. */
function outcomes(breath: BreathOutcome, samples: [number, number][]): [number, PressureAction][] {
  const out: [number, PressureAction][] = [];
  for (const [t, p] of samples) {
    const action = breath.update(p, t);
    if (action !== null) out.push([t, action]);
  }
  return out;
}

describe("BreathOutcome", () => {
  it("gives exactly one hard puff for a rise through soft to hard, on its first hard sample", () => {
    const samples: [number, number][] = [
      [0, 0],
      [16, 0.2],
      [32, 0.3],
      [48, 0.45],
      [64, 0.65],
      [80, 0.8],
      [96, 0.5],
      [112, 0.2],
      [128, 0.03],
      [144, 0],
    ];
    expect(outcomes(new BreathOutcome(), samples)).toEqual([[64, "hard_puff"]]);
  });

  it("gives a soft action when a breath that stayed soft long enough ends", () => {
    // Soft from t = 10 to the release at t = 160: 150 ms >= 120 ms.
    const samples: [number, number][] = [
      [0, 0],
      [10, 0.2],
      [50, 0.3],
      [100, 0.25],
      [150, 0.15],
      [160, 0.01],
    ];
    expect(outcomes(new BreathOutcome(), samples)).toEqual([[160, "soft_puff"]]);
    const sip: [number, number][] = samples.map(([t, p]) => [t, -p]);
    expect(outcomes(new BreathOutcome(), sip)).toEqual([[160, "soft_sip"]]);
  });

  it("ignores a soft breath shorter than minSoftMs (each sample lasting until the next)", () => {
    const breath = new BreathOutcome();
    expect(
      outcomes(breath, [
        [0, 0.2],
        [60, 0.2],
        [119, 0],
      ]),
    ).toEqual([]);
    expect(
      outcomes(breath, [
        [200, 0.2],
        [260, 0.2],
        [320, 0],
      ]),
    ).toEqual([[320, "soft_puff"]]); // exactly 120 ms
    expect(
      outcomes(new BreathOutcome(DEFAULT_THRESHOLDS, { minSoftMs: 50 }), [
        [0, 0.2],
        [60, 0],
      ]),
    ).toEqual([[60, "soft_puff"]]);
  });

  it("does not count time above release but below the soft band", () => {
    // Soft only from 0 to 50; 0.07 is neutral (< 0.1) yet the breath lasts (>= 0.05).
    expect(
      outcomes(new BreathOutcome(), [
        [0, 0.2],
        [50, 0.07],
        [300, 0.07],
        [310, 0],
      ]),
    ).toEqual([]);
    expect(
      outcomes(new BreathOutcome(), [
        [0, 0.07],
        [500, 0.07],
        [510, 0],
      ]),
    ).toEqual([]);
  });

  it("gives nothing while a breath goes on, however long it is soft", () => {
    const breath = new BreathOutcome();
    expect(
      outcomes(breath, [
        [0, 0.2],
        [1000, 0.2],
        [2000, 0.3],
      ]),
    ).toEqual([]);
    expect(breath.update(0.7, 2100)).toBe("hard_puff"); // it still became hard: no soft puff
    expect(breath.update(0, 2200)).toBeNull();
  });

  it("gives one hard action per breath: nothing more until the pressure falls below release", () => {
    const samples: [number, number][] = [
      [0, 0.7],
      [20, 0.3],
      [40, 0.7],
      [60, 0.06],
      [80, -0.7],
      [100, 0.02],
      [120, -0.7],
    ];
    expect(outcomes(new BreathOutcome(), samples)).toEqual([
      [0, "hard_puff"],
      [120, "hard_sip"],
    ]);
  });

  it("reads the hard band with hysteresis and the spec's thresholds", () => {
    // -0.55 is hard for the asymmetric sip (hard 0.5), soft for the defaults.
    expect(
      outcomes(new BreathOutcome(ASYMMETRIC), [
        [0, -0.55],
        [200, 0],
      ]),
    ).toEqual([[0, "hard_sip"]]);
    expect(
      outcomes(new BreathOutcome(), [
        [0, -0.55],
        [200, 0],
      ]),
    ).toEqual([[200, "soft_sip"]]);
  });

  it("forgets the breath on reset", () => {
    const breath = new BreathOutcome();
    breath.update(0.7, 0);
    breath.reset();
    expect(breath.update(0.7, 10)).toBe("hard_puff");
  });
});
