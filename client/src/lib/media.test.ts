import { describe, expect, it } from "vitest";
import { playedSeconds } from "./media";

const ranges = (spans: Array<[number, number]>) => ({
  length: spans.length,
  start: (i: number) => spans[i]?.[0] ?? 0,
  end: (i: number) => spans[i]?.[1] ?? 0,
});

describe("playedSeconds", () => {
  it("adds played ranges, counting overlaps once", () => {
    expect(playedSeconds(ranges([[0, 2.5]]))).toBe(2.5);
    expect(
      playedSeconds(
        ranges([
          [4, 6],
          [0, 2],
          [1, 3],
        ]),
      ),
    ).toBe(5);
    expect(playedSeconds(ranges([]))).toBe(0);
    expect(playedSeconds(null)).toBe(0);
  });
});
