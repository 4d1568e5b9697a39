import { describe, expect, it } from "vitest";
import { buttonsDown } from "../../input/fakePad";
import type { PadState } from "../../input/gamepad";
import { DEFAULT_THRESHOLDS } from "../../input/pressure";
import type { GamepadPressure, SwitchButtons } from "../../input/spec";
import { DeviceAnswers, MAX_SAMPLES } from "./deviceAnswers";
import { howTo } from "./deviceHow";

const PRESSURE: GamepadPressure = {
  device: "gamepad-pressure",
  axis: 0,
  invert: false,
  thresholds: DEFAULT_THRESHOLDS,
  useDeviceCheck: true,
};
const HEAD: SwitchButtons = {
  device: "buttons",
  interface: "head-array",
  map: { "button:0": "left", "button:1": "right", "button:2": "back" },
  useDeviceCheck: true,
};

const pad = (axes: number[], buttons: boolean[] = []): PadState => ({
  kind: "connected",
  pad: { index: 0, id: "A", mapping: "", axes, buttons, timestamp: 0 },
});

/** Feeds pressures 16 ms apart from `t0`; returns what counted per poll. */
function breathe(answers: DeviceAnswers, ps: readonly number[], t0 = 0): (string | null)[] {
  return ps.map((p, i) => answers.poll(pad([p]), t0 + i * 16));
}

/** A DeviceAnswers whose pad has been seen at rest, with a window open; `heard` collects what counted. */
function opened(spec: GamepadPressure | SwitchButtons = PRESSURE) {
  const answers = new DeviceAnswers(spec);
  const heard: string[] = [];
  answers.poll(spec.device === "buttons" ? pad([], buttonsDown(3)) : pad([0]), 0);
  answers.open("p:0", (a) => heard.push(a));
  return { answers, heard };
}

describe("DeviceAnswers: pressure", () => {
  it("answers a hard breath with the hard action, never the soft one it passes", () => {
    const { answers, heard } = opened();
    expect(breathe(answers, [0.2, 0.3, 0.45, 0.7, 0.8, 0.3, 0], 100)).toEqual([null, null, null, "hard_puff", null, null, null]);
    expect(heard).toEqual(["hard_puff"]);
  });

  it("answers a soft breath when it ends", () => {
    const { answers, heard } = opened();
    expect(breathe(answers, [-0.2, -0.2, -0.2, -0.2, -0.2, -0.2, -0.2, -0.2, -0.2, 0], 100).at(-1)).toBe("soft_sip");
    expect(heard).toEqual(["soft_sip"]);
  });

  it("measures a soft breath by the pad's timestamps, whenever the page polls it", () => {
    const { answers, heard } = opened();
    const at = (p: number, timestamp: number): PadState => ({
      kind: "connected",
      pad: { index: 0, id: "A", mapping: "", axes: [p], buttons: [], timestamp },
    });
    expect(answers.poll(at(-0.2, 1000), 1100)).toBeNull(); // seen 100 ms after it began
    expect(answers.poll(at(-0.2, 1000), 1117)).toBeNull();
    expect(answers.poll(at(0, 1150), 1160)).toBe("soft_sip"); // 150 ms in the band by the pad's clock
    expect(heard).toEqual(["soft_sip"]);
  });

  it("ignores a breath begun before the window opened, until the device is back at rest", () => {
    const answers = new DeviceAnswers(PRESSURE);
    const heard: string[] = [];
    breathe(answers, [0, 0.2, 0.25]); // the breath starts in the blank
    answers.open("p:1", (a) => heard.push(a));
    // It turns hard while the prompt is shown: not an answer.
    expect(breathe(answers, [0.5, 0.7, 0.3], 100)).toEqual([null, null, null]);
    // A soft breath begun before the prompt and ended in it: not an answer either.
    answers.close("p:1");
    breathe(answers, [0, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2], 200); // released; a soft breath begins in the blank
    answers.open("p:2", (a) => heard.push(a));
    expect(breathe(answers, [0.2, 0], 400)).toEqual([null, null]); // it ends (soft puff) while the prompt is shown
    // Back at rest: the next breath counts.
    expect(breathe(answers, [0.7, 0], 500)).toEqual(["hard_puff", null]);
    expect(heard).toEqual(["hard_puff"]);
  });

  it("counts nothing without an open window, and one action per window", () => {
    const answers = new DeviceAnswers(PRESSURE);
    const heard: string[] = [];
    expect(breathe(answers, [0, 0.7, 0])).toEqual([null, null, null]);
    answers.open("p:0", (a) => heard.push(a));
    expect(breathe(answers, [0.7, 0, -0.7, 0], 100)).toEqual(["hard_puff", null, null, null]);
    answers.close("p:0");
    answers.close("p:0");
    answers.open("p:1", (a) => heard.push(a));
    expect(breathe(answers, [-0.7, 0], 200)).toEqual(["hard_sip", null]);
    expect(heard).toEqual(["hard_puff", "hard_sip"]);
  });

  it("never counts the gesture that woke the pad", () => {
    const answers = new DeviceAnswers(PRESSURE);
    const heard: string[] = [];
    answers.open("intro", (a) => heard.push(a));
    expect(answers.poll({ kind: "waiting" }, 0)).toBeNull();
    expect(breathe(answers, [0.8, 0.6, 0], 16)).toEqual([null, null, null]); // adopted mid-breath
    expect(breathe(answers, [0.8], 100)).toEqual(["hard_puff"]);
  });

  it("keeps the axis values of the open window as live trials send them, the latest MAX_SAMPLES", () => {
    const answers = new DeviceAnswers({ ...PRESSURE, invert: true });
    breathe(answers, [0.3, 0.3]);
    expect(answers.takeSamples()).toBeUndefined(); // no window yet
    answers.open("p:0", () => undefined);
    breathe(answers, [0, -0.25, -0.5], 100);
    expect(answers.takeSamples()).toEqual([0, -0.25, -0.5]); // as reported, not inverted
    breathe(
      answers,
      Array.from({ length: MAX_SAMPLES }, (_, i) => i / 10_000),
      200,
    );
    const samples = answers.takeSamples() ?? [];
    expect(samples).toHaveLength(MAX_SAMPLES);
    expect(samples[0]).toBe(0);
    // Its first 8 values rest (within the neutral band): their mean is the offset taken off the rest.
    const offset = 3.5 / 10_000;
    expect(samples.at(-1)).toBeCloseTo(((MAX_SAMPLES - 1) / 10_000 - offset) / (1 - offset), 12);
    answers.open("p:1", () => undefined);
    expect(answers.takeSamples()).toBeUndefined(); // a new window starts afresh
  });

  it("shows the level with hysteresis", () => {
    const answers = new DeviceAnswers(PRESSURE);
    breathe(answers, [0.7, 0.5]);
    expect(answers.level).toBe("hard_puff");
  });
});

describe("DeviceAnswers: buttons", () => {
  it("answers a press, not a button held since before the window", () => {
    const { answers, heard } = opened(HEAD);
    expect(answers.poll(pad([], buttonsDown(3, 2)), 16)).toBe("back");
    answers.close("p:0");
    answers.poll(pad([], buttonsDown(3)), 32);
    answers.poll(pad([], buttonsDown(3, 0)), 48); // pressed in the blank
    answers.open("p:1", (a) => heard.push(a));
    expect(answers.poll(pad([], buttonsDown(3, 0)), 64)).toBeNull();
    expect(answers.poll(pad([], buttonsDown(3, 0, 1)), 80)).toBeNull(); // not at rest since
    expect(answers.poll(pad([], buttonsDown(3)), 96)).toBeNull();
    expect(answers.poll(pad([], buttonsDown(3, 1)), 112)).toBe("right");
    expect(heard).toEqual(["back", "right"]);
    expect(answers.takeSamples()).toBeUndefined();
  });

  it("says how each action is produced", () => {
    expect(howTo(HEAD, "back")).toBe("button 3");
    expect(howTo({ ...HEAD, map: { "button:4": "left", "button:1": "left" } }, "left")).toBe("button 2 or button 5");
    expect(howTo(HEAD, "soft_puff")).toBeNull();
    expect(howTo(PRESSURE, "hard_sip")).toBe("suck hard");
  });
});

describe("DeviceAnswers: a sensor that rests off zero", () => {
  it("takes its resting value off, so it comes to rest above the release level and answers", () => {
    const answers = new DeviceAnswers(PRESSURE);
    const heard: string[] = [];
    breathe(answers, new Array<number>(8).fill(0.08)); // above release (0.05), inside the neutral band (0.1)
    answers.open("p:0", (a) => heard.push(a));
    // (0.75 - 0.08) / 0.92 = 0.73: hard; back at the resting 0.08 is 0.
    expect(breathe(answers, [0.08, 0.75, 0.08], 200)).toEqual([null, "hard_puff", null]);
    expect(heard).toEqual(["hard_puff"]);
    expect(answers.takeSamples()?.[1]).toBeCloseTo(0.67 / 0.92);
  });

  it("does not take a soft breath for rest", () => {
    const answers = new DeviceAnswers(PRESSURE);
    breathe(answers, new Array<number>(12).fill(0.2)); // a soft puff from the start
    breathe(answers, [0], 300);
    const heard: string[] = [];
    answers.open("p:0", (a) => heard.push(a));
    expect(breathe(answers, [0.75, 0], 400)).toEqual(["hard_puff", null]); // full scale: no offset taken
    expect(answers.takeSamples()?.[0]).toBeCloseTo(0.75);
  });
});
