import { describe, expect, it } from "vitest";
import { actionLabel, goalName, goalNames, interventionNote, percent, percentLabel } from "./assistanceText";

const SIP_AND_PUFF = { ArrowUp: "soft puff", w: "soft puff", ArrowDown: "soft sip", s: "soft sip", " ": "hard puff", n: "hard sip" };
const HEAD_ARRAY = { ArrowLeft: "left switch", ArrowRight: "right switch", " ": "back switch" };

describe("the assistance panel's words", () => {
  it("names a goal by the scene's name, else by its number", () => {
    const names = goalNames({
      goals: [
        { x: 0, y: 0, name: "mug" },
        { x: 1, y: 0, name: null },
        { x: 2, y: 0 },
      ],
    });
    expect(names).toEqual(["mug", null, null]);
    expect([0, 1, 2].map((k) => goalName(names, k))).toEqual(["mug", "goal 2", "goal 3"]);
    expect(goalName([], 4)).toBe("goal 5");
    expect(goalNames({})).toEqual([]);
  });

  it("writes shares as whole percentages", () => {
    expect([0, 0.004, 0.005, 0.424, 0.999, 1, 1.3, -0.2].map(percent)).toEqual([0, 0, 1, 42, 100, 100, 100, 0]);
    expect(percentLabel(42)).toBe("42\u00a0%");
  });

  it("calls interface actions by the device's labels, else by their names made readable", () => {
    expect(actionLabel("soft_puff", SIP_AND_PUFF)).toBe("soft puff");
    expect(actionLabel("left", HEAD_ARRAY)).toBe("left switch");
    expect(actionLabel("hard_sip", {})).toBe("hard sip");
    expect(actionLabel("mode-next", {})).toBe("mode next");
  });

  it("notes a corrected or a blocked action, and nothing else", () => {
    expect(interventionNote({ phiM: "soft_sip", phiOut: "soft_puff", reason: "corrected" }, SIP_AND_PUFF)).toBe(
      "Corrected: soft sip \u2192 soft puff",
    );
    expect(interventionNote({ phiM: "hard_sip", phiOut: "none", reason: "filtered" }, SIP_AND_PUFF)).toBe("Blocked: hard sip");
    expect(interventionNote({ phiM: "right", phiOut: "left", reason: "corrected" }, HEAD_ARRAY)).toBe(
      "Corrected: right switch \u2192 left switch",
    );
    for (const reason of ["agrees", "uncertain", "unassisted"])
      expect(interventionNote({ phiM: "soft_sip", phiOut: "soft_sip", reason }, SIP_AND_PUFF)).toBeNull();
    expect(interventionNote(null, SIP_AND_PUFF)).toBeNull();
  });
});
