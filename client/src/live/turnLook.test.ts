import { describe, expect, it } from "vitest";
import { HUMAN_TURN } from "./turn";
import { AUTONOMY_TURN_COLOUR, HUMAN_TURN_COLOUR, mixColour, turnColour } from "./turnLook";

describe("the turn's colour", () => {
  it("mixes two colours channel by channel", () => {
    expect(mixColour("#000000", "#ffffff", 0.5)).toBe("#808080");
    expect(mixColour("#102030", "#305070", 0)).toBe("#102030");
    expect(mixColour("#102030", "#305070", 1)).toBe("#305070");
    expect(mixColour("#102030", "#305070", 0.25)).toBe("#182c40");
    expect(mixColour("#102030", "#305070", 7)).toBe("#305070");
    expect(() => mixColour("blue", "#ffffff", 0.5)).toThrow();
  });

  it("is blue in the participant's turn, red in the robot's, and goes from one to the other as the countdown runs", () => {
    expect(turnColour(HUMAN_TURN)).toBe(HUMAN_TURN_COLOUR);
    expect(turnColour({ turn: "autonomy", countdownLeft: null, countdownProgress: 1 })).toBe(AUTONOMY_TURN_COLOUR);
    const at = (p: number) => turnColour({ turn: "countdown", countdownLeft: 1 - p, countdownProgress: p });
    expect(at(0)).toBe(HUMAN_TURN_COLOUR);
    expect(at(1)).toBe(AUTONOMY_TURN_COLOUR);
    const red = (hex: string) => parseInt(hex.slice(1, 3), 16);
    const blue = (hex: string) => parseInt(hex.slice(5, 7), 16);
    const reds = [0, 0.25, 0.5, 0.75, 1].map((p) => red(at(p)));
    const blues = [0, 0.25, 0.5, 0.75, 1].map((p) => blue(at(p)));
    expect(reds).toEqual([...reds].sort((a, b) => a - b));
    expect(blues).toEqual([...blues].sort((a, b) => b - a));
    expect(at(0.5)).toBe(mixColour(HUMAN_TURN_COLOUR, AUTONOMY_TURN_COLOUR, 0.5));
  });
});
