import { describe, expect, it } from "vitest";
import { deviceHelpRows } from "./deviceHelp";
import { DEFAULT_THRESHOLDS } from "./pressure";
import type { GamepadJoystick, GamepadPressure, KeyboardDevice, SwitchButtons } from "./spec";

const stick: GamepadJoystick = { device: "gamepad-joystick", axes: [0, 1], deadZone: 0.15 };
const pressure: GamepadPressure = { device: "gamepad-pressure", axis: 0, invert: false, thresholds: DEFAULT_THRESHOLDS };
const PLUS = "move + along the active mode";
const MINUS = "move \u2212 along the active mode";

describe("deviceHelpRows for a joystick", () => {
  it("lists the stick and one button per mode under direct switching", () => {
    expect(deviceHelpRows(stick, 3, "direct")).toEqual([
      { control: "Stick", text: "move in the active mode" },
      { control: "Button 1 (index 0)", text: "switch to mode 1" },
      { control: "Button 2 (index 1)", text: "switch to mode 2" },
      { control: "Button 3 (index 2)", text: "switch to mode 3" },
    ]);
  });

  it("lists next and previous under cyclic switching, next only under unidirectional", () => {
    expect(deviceHelpRows(stick, 3, "bidirectional-cyclic").slice(1)).toEqual([
      { control: "Button 1 (index 0)", text: "next mode" },
      { control: "Button 2 (index 1)", text: "previous mode" },
    ]);
    expect(deviceHelpRows(stick, 3, "unidirectional-cyclic").slice(1)).toEqual([{ control: "Button 1 (index 0)", text: "next mode" }]);
  });

  it("follows the served modeButtons, in button order, and adds the twist of a third axis", () => {
    const rows = deviceHelpRows({ ...stick, axes: [0, 1, 5], modeButtons: { "mode:1": 7, "mode:0": 4 } }, 2, "direct");
    expect(rows.map((r) => r.control)).toEqual(["Stick", "Twist", "Button 5 (index 4)", "Button 8 (index 7)"]);
    expect(rows[3]?.text).toBe("switch to mode 2");
  });

  it("has no mode buttons with a single mode", () => {
    expect(deviceHelpRows(stick, 1, "direct")).toEqual([{ control: "Stick", text: "move in the active mode" }]);
  });
});

describe("deviceHelpRows for a pressure sensor (sip-and-puff f)", () => {
  it("maps soft breaths to motion and hard breaths to the cyclic mode switches", () => {
    expect(deviceHelpRows(pressure, 3, "bidirectional-cyclic")).toEqual([
      { control: "Soft puff", text: PLUS },
      { control: "Soft sip", text: MINUS },
      { control: "Hard puff", text: "next mode" },
      { control: "Hard sip", text: "previous mode" },
    ]);
  });

  it("leaves out the hard sip under unidirectional switching, and both hard breaths with one mode", () => {
    expect(deviceHelpRows(pressure, 3, "unidirectional-cyclic").map((r) => r.control)).toEqual(["Soft puff", "Soft sip", "Hard puff"]);
    expect(deviceHelpRows(pressure, 1, "bidirectional-cyclic").map((r) => r.control)).toEqual(["Soft puff", "Soft sip"]);
    // Direct switching with several modes has no sip-and-puff actions (the server refuses it).
    expect(deviceHelpRows(pressure, 3, "direct").map((r) => r.control)).toEqual(["Soft puff", "Soft sip"]);
  });
});

describe("deviceHelpRows for switches", () => {
  it("reads a head array: left and right move, back cycles the modes", () => {
    const head: SwitchButtons = { device: "buttons", interface: "head-array" };
    expect(deviceHelpRows(head, 3, "unidirectional-cyclic")).toEqual([
      { control: "Button 1 (index 0)", text: `Left switch: ${PLUS}` },
      { control: "Button 2 (index 1)", text: `Right switch: ${MINUS}` },
      { control: "Button 3 (index 2)", text: "Back switch: next mode" },
    ]);
  });

  it("follows the served map in button order and leaves out actions f does not use", () => {
    const sip: SwitchButtons = {
      device: "buttons",
      interface: "sip-and-puff",
      map: { "button:9": "hard_sip", "button:4": "hard_puff", "button:0": "soft_sip", "button:1": "soft_puff" },
    };
    expect(deviceHelpRows(sip, 2, "unidirectional-cyclic")).toEqual([
      { control: "Button 1 (index 0)", text: `Soft sip: ${MINUS}` },
      { control: "Button 2 (index 1)", text: `Soft puff: ${PLUS}` },
      { control: "Button 5 (index 4)", text: "Hard puff: next mode" },
    ]);
    expect(deviceHelpRows(sip, 2, "bidirectional-cyclic").at(-1)).toEqual({
      control: "Button 10 (index 9)",
      text: "Hard sip: previous mode",
    });
  });
});

describe("deviceHelpRows for a keyboard device", () => {
  it("groups the emulation keys of a sip-and-puff by action, in f's order", () => {
    const keys: KeyboardDevice = { device: "keys", interface: "sip-and-puff" };
    expect(deviceHelpRows(keys, 3, "bidirectional-cyclic")).toEqual([
      { control: "\u2191 / W", text: `Soft puff: ${PLUS}` },
      { control: "\u2193 / S", text: `Soft sip: ${MINUS}` },
      { control: "Space / Page Up", text: "Hard puff: next mode" },
      { control: "N / Page Down", text: "Hard sip: previous mode" },
    ]);
  });

  it("reads a head array's keys and the served key map", () => {
    expect(deviceHelpRows({ device: "keys", interface: "head-array" }, 6, "unidirectional-cyclic")).toEqual([
      { control: "\u2190 / A", text: `Left switch: ${PLUS}` },
      { control: "\u2192 / D", text: `Right switch: ${MINUS}` },
      { control: "Space / B", text: "Back switch: next mode" },
    ]);
    const custom: KeyboardDevice = {
      device: "keys",
      interface: "sip-and-puff",
      keys: { j: "soft_puff", k: "soft_sip", Enter: "hard_puff", x: "hard_sip" },
    };
    expect(deviceHelpRows(custom, 2, "unidirectional-cyclic")).toEqual([
      { control: "J", text: `Soft puff: ${PLUS}` },
      { control: "K", text: `Soft sip: ${MINUS}` },
      { control: "Enter", text: "Hard puff: next mode" },
    ]);
  });
});
