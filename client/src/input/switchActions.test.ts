import { describe, expect, it } from "vitest";
import { buttonsDown } from "./fakePad";
import type { PadSnapshot } from "./gamepad";
import { DEFAULT_THRESHOLDS } from "./pressure";
import type { GamepadPressure, KeyboardDevice, SwitchButtons } from "./spec";
import { actionLabel, SwitchActionReader } from "./switchActions";

const pad = (axes: number[], buttons: boolean[] = []): PadSnapshot => ({ index: 0, id: "A", mapping: "", axes, buttons, timestamp: 0 });

const pressure = (over: Partial<GamepadPressure> = {}): GamepadPressure => ({
  device: "gamepad-pressure",
  axis: 1,
  invert: false,
  thresholds: DEFAULT_THRESHOLDS,
  keys: { ArrowUp: "soft_puff", W: "soft_puff", " ": "hard_puff" },
  ...over,
});

const headArray: SwitchButtons = { device: "buttons", interface: "head-array" };

describe("SwitchActionReader on a pressure sensor", () => {
  it("reads the spec's axis as breaths: a hard breath gives one hard puff, never the soft puff it passes", () => {
    const reader = new SwitchActionReader(pressure());
    const ps = [0, 0.2, 0.45, 0.7, 0.8, 0.3, 0];
    const out = ps.map((p, i) => reader.pad(pad([0.99, p]), i * 16));
    expect(out).toEqual([null, null, null, "hard_puff", null, null, null]);
  });

  it("gives a soft sip when a long enough soft breath ends; honours invert and minSoftMs", () => {
    const inverted = new SwitchActionReader(pressure({ invert: true }));
    expect([0, 0.2, 0.2, 0].map((p, i) => inverted.pad(pad([0, p]), i * 100))).toEqual([null, null, null, "soft_sip"]);
    const quick = new SwitchActionReader(pressure(), { minSoftMs: 10 });
    expect([0.2, 0].map((p, i) => quick.pad(pad([0, p]), i * 20))).toEqual([null, "soft_puff"]);
    const slow = new SwitchActionReader(pressure());
    expect([0.2, 0].map((p, i) => slow.pad(pad([0, p]), i * 20))).toEqual([null, null]);
  });

  it("times a breath by the pad's timestamps, not by when the page polled it", () => {
    const stamped = (p: number, timestamp: number): PadSnapshot => ({ ...pad([0, p]), timestamp });
    // 130 ms in the soft band by the pad's clock; the page polled its start 80 ms late and its end at once.
    const late = new SwitchActionReader(pressure());
    expect(late.pad(stamped(0, 900), 1000)).toBeNull();
    expect(late.pad(stamped(0.2, 1000), 1080)).toBeNull();
    expect(late.pad(stamped(0.2, 1000), 1100)).toBeNull(); // polls of a steady hold add nothing
    expect(late.pad(stamped(0, 1130), 1131)).toBe("soft_puff"); // by the poll times: 51 ms, too short
    // 100 ms by the pad's clock, but the release was polled only 300 ms after the start (a stalled page).
    const stalled = new SwitchActionReader(pressure());
    expect(stalled.pad(stamped(0.2, 2000), 2000)).toBeNull();
    expect(stalled.pad(stamped(0, 2100), 2300)).toBeNull();
    // A pad without timestamps: the poll times, as they are.
    const unstamped = new SwitchActionReader(pressure());
    expect([0.2, 0.2, 0].map((p, i) => unstamped.pad(stamped(p, 0), 3000 + i * 70))).toEqual([null, null, "soft_puff"]);
  });

  it("uses the spec's thresholds", () => {
    const thresholds = { ...DEFAULT_THRESHOLDS, sip: { soft: 0.08, softLimit: 0.3, hard: 0.5 } };
    const reader = new SwitchActionReader(pressure({ thresholds }));
    expect(reader.pad(pad([0, -0.55]), 0)).toBe("hard_sip");
  });

  it("gives nothing without a pad or without the axis", () => {
    const reader = new SwitchActionReader(pressure());
    expect(reader.pad(null, 0)).toBeNull();
    expect(reader.pad(pad([0.9]), 10)).toBeNull(); // no axis 1
  });

  it("shows the band with hysteresis as the level", () => {
    const reader = new SwitchActionReader(pressure());
    expect([0.3, 0.5, 0.7, 0.5, 0.3, 0.5, 0].map((p) => reader.level(pad([0, p])))).toEqual([
      "soft_puff",
      "soft_puff",
      "hard_puff",
      "hard_puff",
      "soft_puff",
      "soft_puff",
      "none",
    ]);
    expect(reader.level(null)).toBe("none");
    expect(reader.level(null, ["w"])).toBe("soft_puff");
  });
});

describe("SwitchActionReader on switches", () => {
  it("fires a mapped button's action once per press (its rising edge)", () => {
    const reader = new SwitchActionReader(headArray); // default map: left, right, back on 0..2
    expect(reader.pad(pad([], buttonsDown(4)), 0)).toBeNull();
    expect(reader.pad(pad([], buttonsDown(4, 2)), 10)).toBe("back");
    expect(reader.pad(pad([], buttonsDown(4, 2)), 20)).toBeNull(); // held
    expect(reader.pad(pad([], buttonsDown(4)), 30)).toBeNull();
    expect(reader.pad(pad([], buttonsDown(4, 0)), 40)).toBe("left");
    expect(reader.pad(pad([], buttonsDown(4, 0, 1)), 50)).toBe("right");
    expect(reader.pad(pad([], buttonsDown(4, 3)), 60)).toBeNull(); // unmapped
  });

  it("gives the first in map order when several buttons rise together", () => {
    const reader = new SwitchActionReader({ ...headArray, map: { "button:5": "back", "button:1": "left" } });
    expect(reader.pad(pad([], buttonsDown(8, 1, 5)), 0)).toBe("back");
    expect(reader.pad(pad([], buttonsDown(8, 0)), 10)).toBeNull(); // button 0 is not mapped here
  });

  it("freezes the button states while the pad is gone, so a held button does not fire again", () => {
    const reader = new SwitchActionReader(headArray);
    expect(reader.pad(pad([], buttonsDown(3, 1)), 0)).toBe("right");
    expect(reader.pad(null, 10)).toBeNull();
    expect(reader.pad(pad([], buttonsDown(3, 1)), 20)).toBeNull();
    reader.reset();
    expect(reader.pad(pad([], buttonsDown(3, 1)), 30)).toBe("right");
  });

  it("shows the first held mapped button as the level", () => {
    const reader = new SwitchActionReader(headArray);
    expect(reader.level(pad([], buttonsDown(3, 1, 2)))).toBe("right");
    expect(reader.level(pad([], buttonsDown(3)))).toBe("none");
    expect(reader.level(pad([], buttonsDown(3)), ["ArrowLeft"])).toBe("left"); // the default emulation keys
  });
});

describe("SwitchActionReader.key", () => {
  it("maps the spec's keys, single characters in either case", () => {
    const reader = new SwitchActionReader(pressure());
    expect(reader.key("ArrowUp")).toBe("soft_puff");
    expect(reader.key("w")).toBe("soft_puff");
    expect(reader.key("W")).toBe("soft_puff");
    expect(reader.key(" ")).toBe("hard_puff");
    expect(reader.key("arrowup")).toBeNull(); // names are case-sensitive
    expect(reader.key("x")).toBeNull();
  });

  it("falls back on the interface's emulation keys when the spec has none", () => {
    const sip: KeyboardDevice = { device: "keys", interface: "sip-and-puff" };
    const keys = new SwitchActionReader(sip);
    expect(keys.key("PageDown")).toBe("hard_sip");
    expect(keys.key("N")).toBe("hard_sip");
    expect(keys.key("ArrowDown")).toBe("soft_sip");
    expect(keys.pad(pad([0.9], [true]), 0)).toBeNull(); // a keys device reads no pad
    const head = new SwitchActionReader({ device: "keys", interface: "head-array" });
    expect(head.key("b")).toBe("back");
    expect(head.key("d")).toBe("right");
  });
});

describe("actionLabel", () => {
  it("names actions for the participant", () => {
    expect(actionLabel("soft_puff")).toBe("Soft puff");
    expect(actionLabel("hard_sip")).toBe("Hard sip");
    expect(actionLabel("left")).toBe("Left switch");
    expect(actionLabel("right")).toBe("Right switch");
    expect(actionLabel("back")).toBe("Back switch");
    expect(actionLabel("none")).toBe("None");
    expect(actionLabel("button:0")).toBe("Button 1");
    expect(actionLabel("mode:2")).toBe("Mode 3");
    expect(actionLabel("mode_next")).toBe("Next mode");
    expect(actionLabel("mode_prev")).toBe("Previous mode");
    expect(actionLabel("open_gripper")).toBe("Open gripper");
  });
});
