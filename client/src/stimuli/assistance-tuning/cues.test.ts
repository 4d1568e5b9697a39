import { describe, expect, it } from "vitest";
import { ALL_CUES, cueFromAlternatives, cueFromPhrase, cueKeys } from "./cues";

describe("cues", () => {
  it("number the allowed cues 1, 2, … in the spec's order", () => {
    expect([...cueKeys(["less", "little_more"])]).toEqual([
      ["1", "less"],
      ["2", "little_more"],
    ]);
    expect(cueKeys(ALL_CUES).get("4")).toBe("little_less");
  });

  it.each([
    ["More", "more"],
    ["less please", "less"],
    ["A little more", "little_more"],
    ["little less", "little_less"],
    ["a BIT more", "little_more"],
    ["bit less", "little_less"],
    ["a little bit more", "little_more"],
    ["moreover", null],
    ["hello", null],
  ] as const)("map the phrase %j to %j", (phrase, cue) => {
    expect(cueFromPhrase(phrase)).toBe(cue);
  });

  it("take the first alternative that names an allowed cue", () => {
    expect(cueFromAlternatives(["a little more", "more"], ["more", "less"])).toBe("more");
    expect(cueFromAlternatives(["four", "nor"], ALL_CUES)).toBeNull();
  });
});
