import { describe, expect, it } from "vitest";
import { inferenceCertainty, inferredProbability, parseShownAssistance } from "./assistance";
import { inferredGoalOpacity } from "./assistanceLook";

describe("a snapshot's assistance", () => {
  it("reads belief, inferred goal, alpha and the interface layer's outcome", () => {
    const shown = parseShownAssistance({
      belief: [0.7, 0.3],
      inferred_goal: 0,
      alpha: 0.42,
      interface: { phi_m: "soft_sip", phi_out: "soft_puff", reason: "corrected" },
    });
    expect(shown).toEqual({
      belief: [0.7, 0.3],
      inferredGoal: 0,
      alpha: 0.42,
      interface: { phiM: "soft_sip", phiOut: "soft_puff", reason: "corrected" },
      turn: null,
    });
    expect(parseShownAssistance({ belief: [1], inferred_goal: 0, alpha: 0.7 })?.interface).toBeNull();
  });

  it("reads chapter 6's turn and countdown", () => {
    const shown = parseShownAssistance({
      belief: [0.5, 0.5],
      inferred_goal: 0,
      alpha: 0,
      turn: "countdown",
      countdown_left: 1.2,
      countdown_progress: 0.4,
    });
    expect(shown?.turn).toEqual({ turn: "countdown", countdownLeft: 1.2, countdownProgress: 0.4 });
    expect(
      parseShownAssistance({ belief: [1], inferred_goal: 0, alpha: 0, turn: "autonomy", countdown_left: null, countdown_progress: null })
        ?.turn,
    ).toEqual({ turn: "autonomy", countdownLeft: null, countdownProgress: 1 });
  });

  it("is absent without shared control, and when it cannot be shown", () => {
    for (const json of [
      undefined,
      null,
      {},
      { belief: [0.5, 0.5], inferred_goal: 2, alpha: 0 },
      { belief: [0.5, "x"], inferred_goal: 0, alpha: 0 },
      { belief: [1], inferred_goal: 0.5, alpha: 0 },
    ]) {
      expect(parseShownAssistance(json)).toBeNull();
    }
  });

  it("keeps alpha in [0, 1]", () => {
    expect(parseShownAssistance({ belief: [1], inferred_goal: 0, alpha: 1.2 })?.alpha).toBe(1);
  });

  it("says how far p(g*) is above chance, and marks g* the stronger the surer", () => {
    const at = (belief: number[]) => ({ belief, inferredGoal: belief.indexOf(Math.max(...belief)), alpha: 0, interface: null, turn: null });
    expect(inferredProbability(at([0.2, 0.8]))).toBe(0.8);
    expect(inferenceCertainty(at([0.5, 0.5]))).toBe(0);
    expect(inferenceCertainty(at([0.25, 0.75]))).toBeCloseTo(0.5);
    expect(inferenceCertainty(at([1]))).toBe(1);
    expect(inferredGoalOpacity(at([0.5, 0.5]))).toBeGreaterThan(0);
    expect(inferredGoalOpacity(at([0.1, 0.9]))).toBeGreaterThan(inferredGoalOpacity(at([0.4, 0.6])));
    expect(inferredGoalOpacity(at([0, 1]))).toBeLessThanOrEqual(1);
  });
});
