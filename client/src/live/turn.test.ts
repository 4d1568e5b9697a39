import { describe, expect, it } from "vitest";
import { countdownSeconds, HUMAN_TURN, parseTurn, takesTurns, turnText, type TurnState } from "./turn";

const countdown = (left: number | null, progress = 0.5): TurnState => ({
  turn: "countdown",
  countdownLeft: left,
  countdownProgress: progress,
});

describe("the turn", () => {
  it("is read from a snapshot's assistance, and absent without turn taking", () => {
    expect(parseTurn({ turn: "human", countdown_left: null, countdown_progress: null })).toEqual(HUMAN_TURN);
    expect(parseTurn({ turn: "countdown", countdown_left: 2.2, countdown_progress: 1.3 })).toEqual(countdown(2.2, 1));
    expect(parseTurn({ turn: "countdown", countdown_left: -0.01, countdown_progress: null })).toEqual(countdown(0, 0));
    expect(parseTurn({ turn: "autonomy" })).toEqual({ turn: "autonomy", countdownLeft: null, countdownProgress: 1 });
    expect(parseTurn({ belief: [1] })).toBeNull();
    expect(parseTurn({ turn: "someone" })).toBeNull();
  });

  it("comes from the turn-taking back end only", () => {
    expect(takesTurns({ kind: "turn-taking", parameters: {} })).toBe(true);
    expect(takesTurns({ inference: { type: "dynamic-field" } })).toBe(false);
    expect(takesTurns(null)).toBe(false);
  });

  it("counts down in whole seconds, rounded up, never 0 while it runs", () => {
    expect([3.5, 3.0, 2.01, 1.0, 0.4, 0].map((left) => countdownSeconds(countdown(left)))).toEqual([4, 3, 3, 1, 1, 1]);
    expect(countdownSeconds(HUMAN_TURN)).toBeNull();
    expect(countdownSeconds(countdown(null))).toBeNull();
  });

  it("is worded for the participant", () => {
    expect(turnText(HUMAN_TURN)).toBe("Your turn");
    expect(turnText(countdown(1.6))).toBe("Robot's turn in 2\u00a0s");
    expect(turnText(countdown(null))).toBe("Robot's turn soon");
    expect(turnText({ turn: "autonomy", countdownLeft: null, countdownProgress: 1 })).toBe("Robot's turn");
  });
});
