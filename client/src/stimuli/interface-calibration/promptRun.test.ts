import { describe, expect, it } from "vitest";
import { choiceForKey, isScrollKey, keysOf, labelOf } from "./calibrationKeys";
import { promptOrder, runReducer, shuffled, startRun } from "./promptRun";

/** A small deterministic generator (a linear congruential one), for repeatable shuffles. */
function seeded(seed: number): () => number {
  let s = seed;
  return () => {
    s = (s * 1664525 + 1013904223) % 2 ** 32;
    return s / 2 ** 32;
  };
}

describe("prompt order", () => {
  it("shuffles into a permutation, every order possible", () => {
    const random = seeded(7);
    const seen = new Set<string>();
    for (let i = 0; i < 400; i += 1) {
      const order = shuffled(["a", "b", "c"], random);
      expect([...order].sort()).toEqual(["a", "b", "c"]);
      seen.add(order.join(""));
    }
    expect(seen.size).toBe(6);
  });

  it("gives every prompt once per block", () => {
    const order = promptOrder(["a", "b", "c", "d"], 3, seeded(1));
    expect(order).toHaveLength(12);
    for (let b = 0; b < 3; b += 1) expect(order.slice(b * 4, b * 4 + 4).sort()).toEqual(["a", "b", "c", "d"]);
  });
});

describe("the run", () => {
  it("records answers and timeouts, with a blank between prompts, and finishes after the last", () => {
    let state = startRun(["a", "b"]);
    expect(state).toMatchObject({ index: 0, phase: "prompt" });
    state = runReducer(state, { type: "answer", index: 0, response: "x", rtMs: 120 });
    expect(state.phase).toBe("blank");
    // A late timer of the prompt already answered, or a key in the blank, changes nothing.
    expect(runReducer(state, { type: "answer", index: 0, response: null, rtMs: null })).toBe(state);
    state = runReducer(state, { type: "next" });
    expect(state).toMatchObject({ index: 1, phase: "prompt" });
    expect(runReducer(state, { type: "answer", index: 0, response: "y", rtMs: 5 })).toBe(state);
    state = runReducer(state, { type: "answer", index: 1, response: null, rtMs: null });
    expect(state.phase).toBe("finished");
    expect(runReducer(state, { type: "next" })).toBe(state);
    expect(state.trials).toEqual([
      { prompt: "a", response: "x", rt_ms: 120 },
      { prompt: "b", response: null, rt_ms: null },
    ]);
  });

  it("is finished at once without prompts", () => {
    expect(startRun([]).phase).toBe("finished");
    expect(startRun({ order: [], feedback: true }).phase).toBe("finished");
  });

  it("follows every training answer with feedback, the last one's too, then goes straight on", () => {
    let state = startRun({ order: ["a", "b"], feedback: true });
    state = runReducer(state, { type: "answer", index: 0, response: "x", rtMs: 10 });
    expect(state.phase).toBe("feedback");
    expect(runReducer(state, { type: "answer", index: 0, response: "y", rtMs: 20 })).toBe(state);
    state = runReducer(state, { type: "next" });
    expect(state).toMatchObject({ index: 1, phase: "prompt" });
    state = runReducer(state, { type: "answer", index: 1, response: null, rtMs: null });
    expect(state).toMatchObject({ index: 1, phase: "feedback" });
    state = runReducer(state, { type: "next" });
    expect(state.phase).toBe("finished");
    expect(runReducer(state, { type: "next" })).toBe(state);
    expect(state.trials.map((t) => t.response)).toEqual(["x", null]);
  });

  it("keeps a trial's samples, and gives no samples key without them", () => {
    let state = startRun(["a", "b"]);
    state = runReducer(state, { type: "answer", index: 0, response: "x", rtMs: 5, samples: [0, 0.2, 0.7] });
    state = runReducer(runReducer(state, { type: "next" }), { type: "answer", index: 1, response: "y", rtMs: 6 });
    expect(state.trials[0]).toEqual({ prompt: "a", response: "x", rt_ms: 5, samples: [0, 0.2, 0.7] });
    expect(state.trials[1]).toEqual({ prompt: "b", response: "y", rt_ms: 6 });
    expect(Object.keys(state.trials[1] ?? {})).not.toContain("samples");
  });
});

describe("calibration keys", () => {
  const keys = { ArrowUp: "soft_puff", w: "soft_puff", " ": "hard_puff", n: "hard_sip", x: "other" };
  const choices = ["soft_puff", "hard_puff", "hard_sip"];

  it("map keys to the device's actions, letters in either case", () => {
    expect(choiceForKey(keys, choices, "ArrowUp")).toBe("soft_puff");
    expect(choiceForKey(keys, choices, "W")).toBe("soft_puff");
    expect(choiceForKey(keys, choices, " ")).toBe("hard_puff");
    expect(choiceForKey(keys, choices, "x")).toBeNull(); // not a choice
    expect(choiceForKey(keys, choices, "q")).toBeNull();
  });

  it("name the keys of an action, and its label", () => {
    expect(keysOf(keys, "soft_puff")).toEqual(["↑", "W"]);
    expect(keysOf(keys, "hard_puff")).toEqual(["Space"]);
    expect(labelOf({ soft_puff: "soft puff" }, "soft_puff")).toBe("soft puff");
    expect(labelOf({}, "mode_next")).toBe("mode next");
  });

  it("know the keys that scroll the page, but leave Tab alone", () => {
    for (const key of [" ", "ArrowDown", "PageUp", "PageDown", "End"]) expect(isScrollKey(key)).toBe(true);
    expect(isScrollKey("Tab")).toBe(false);
  });
});
