import { describe, expect, it } from "vitest";
import { FrameBudget } from "./frameBudget";

describe("the frame budget", () => {
  it("ignores the warm-up, then judges the median once", () => {
    const budget = new FrameBudget(30, 2, 5);
    expect(budget.record(500)).toBe(true); // shader compilation
    expect(budget.record(400)).toBe(true);
    for (const ms of [10, 12, 90, 11]) expect(budget.record(ms)).toBe(true);
    expect(budget.record(13)).toBe(true); // median of 10, 11, 12, 13, 90: 12
    expect(budget.median()).toBe(12);
    expect(budget.record(1000)).toBe(true); // judged: a later hiccup changes nothing
  });

  it("says so when most frames are over the budget", () => {
    const budget = new FrameBudget(30, 1, 4);
    budget.record(5);
    const verdicts = [70, 20, 80, 90].map((ms) => budget.record(ms));
    expect(verdicts).toEqual([true, true, true, false]);
    expect(budget.median()).toBe(75); // of 20, 70, 80, 90
    expect(budget.record(1)).toBe(false);
  });
});
