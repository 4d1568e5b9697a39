import { describe, expect, it } from "vitest";
import { LatencyTracker } from "./latency";

describe("LatencyTracker", () => {
  it("measures each input to the first frame whose snapshot acknowledges it", () => {
    const samples: number[] = [];
    const full: number[] = [];
    const tracker = new LatencyTracker(samples, full);
    tracker.inputSent(1, 100);
    tracker.inputSent(2, 110);
    tracker.inputSent(3, 120);
    tracker.frame(0, 0, 115); // nothing acknowledged yet
    expect(samples).toEqual([]);
    tracker.frame(2, 1, 130);
    expect(samples).toEqual([30, 20]);
    expect(full).toEqual([30]);
    tracker.frame(2, 2, 140); // input 2 acknowledged already: no second sample
    expect(samples).toEqual([30, 20]);
    expect(full).toEqual([30, 30]);
    tracker.frame(5, 5, 150);
    expect(samples).toEqual([30, 20, 30]);
    expect(tracker.pending).toBe(0);
  });

  it("forgets inputs of a closed connection", () => {
    const samples: number[] = [];
    const tracker = new LatencyTracker(samples, []);
    tracker.inputSent(7, 0);
    tracker.reset();
    tracker.frame(10, 10, 5);
    expect(samples).toEqual([]);
  });
});
