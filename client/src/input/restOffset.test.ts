import { describe, expect, it } from "vitest";
import { RestOffset } from "./restOffset";

function captured(samples: number[][], indices = [0, 1], frames = samples.length): RestOffset {
  const rest = new RestOffset(indices, frames);
  for (const s of samples) rest.feed(s);
  return rest;
}

describe("RestOffset", () => {
  it("averages each index's resting value over the first frames", () => {
    const rest = new RestOffset([0, 1], 4);
    expect(rest.feed([0.08, -0.05])).toBe(false);
    rest.feed([0.12, -0.05]);
    rest.feed([0.1, -0.05]);
    expect(rest.ready).toBe(false);
    expect(rest.offsets()).toEqual([0, 0]); // nothing before the capture ends
    expect(rest.feed([0.1, -0.05])).toBe(true);
    expect(rest.ready).toBe(true);
    const [a = 0, b = 0] = rest.offsets();
    expect(a).toBeCloseTo(0.1, 12);
    expect(b).toBeCloseTo(-0.05, 12);
    rest.feed([0.9, 0.9]); // ignored once ready
    expect(rest.offsets()[0]).toBeCloseTo(0.1, 12);
  });

  it("subtracts the offsets and rescales each side so full deflection still reaches ±1", () => {
    const rest = captured([[0.1, -0.05]]);
    const near = (got: number[], want: number[]) => want.forEach((w, i) => expect(got[i]).toBeCloseTo(w, 12));
    near(rest.apply([0.1, -0.05]), [0, 0]);
    near(rest.apply([1, -1]), [1, -1]);
    near(rest.apply([-1, 1]), [-1, 1]);
    // Axis 0, o = 0.1: above (0.55 - 0.1) / 0.9 = 0.5; below (-0.35 - 0.1) / 1.1 = -0.40909...
    near(rest.apply([0.55, 0]), [0.5, 0.05 / 1.05]);
    near(rest.apply([-0.35, 0]), [-0.45 / 1.1, 0.05 / 1.05]);
    // Axis 1, o = -0.05: above (0.425 + 0.05) / 1.05 = 0.45238...; below (-0.525 + 0.05) / 0.95 = -0.5.
    near(rest.apply([0.1, 0.425]), [0, 0.475 / 1.05]);
    near(rest.apply([0.1, -0.525]), [0, -0.5]);
  });

  it("touches only its indices, clips, and passes other and non-finite values through", () => {
    const rest = captured([[0, 0.2, 0]], [1]);
    expect(rest.apply([0.7, 0.2, -0.3])).toEqual([0.7, 0, -0.3]);
    expect(rest.apply([0.7, 1.5, 2])).toEqual([0.7, 1, 2]);
    expect(rest.apply([0, Number.NaN])).toEqual([0, Number.NaN]);
    expect(rest.apply([0])).toEqual([0]); // no index 1: not extended
  });

  it("keeps offset 0 on an index already pushed during the capture, and says so", () => {
    const rest = captured([
      [0.05, 0.1],
      [0.05, 0.4],
      [0.05, 0.1],
    ]);
    expect(rest.pushed()).toEqual([false, true]);
    const [a = 0, b] = rest.offsets();
    expect(a).toBeCloseTo(0.05, 12);
    expect(b).toBe(0);
    expect(rest.apply([0.05, 0.3])[1]).toBe(0.3);
  });

  it("has the limit 0.25 and 8 frames by default", () => {
    const rest = new RestOffset([0]);
    for (let i = 0; i < 7; i++) rest.feed([-0.25]);
    expect(rest.ready).toBe(false);
    rest.feed([-0.25]);
    expect(rest.pushed()).toEqual([false]); // |v| = limit is resting still
    expect(rest.offsets()[0]).toBeCloseTo(-0.25, 12);
    const pushed = new RestOffset([0]);
    for (let i = 0; i < 8; i++) pushed.feed([i === 5 ? 0.26 : 0]);
    expect(pushed.pushed()).toEqual([true]);
  });

  it("reads an index never seen during the capture as offset 0", () => {
    expect(captured([[0.1], [Number.NaN]], [0, 3]).offsets()).toEqual([0.1, 0]);
  });

  it("starts a new capture on reset", () => {
    const rest = captured([[0.1, 0.4]]);
    rest.reset();
    expect(rest.ready).toBe(false);
    expect(rest.pushed()).toEqual([false, false]);
    rest.feed([0.2, 0.1]);
    expect(rest.ready).toBe(true);
    expect(rest.offsets()).toEqual([0.2, 0.1]);
  });

  it("settles over resting samples in a row only: a push, or a device not still, starts again", () => {
    const rest = new RestOffset([1], 3, 0.1);
    expect(rest.settle([0.9, 0.05])).toBe(false); // axis 0 is not read
    expect(rest.settle([0, 0.05])).toBe(false);
    expect(rest.settle([0, 0.3])).toBe(false); // a push: again
    expect(rest.settle([0, 0.04], false)).toBe(false); // a button down: again
    expect(rest.corrected([0, 0.5])).toEqual([0, 0.5]); // nothing taken off before it is ready
    rest.settle([0, 0.04]);
    rest.settle([0, 0.05]);
    expect(rest.settle([0, 0.06])).toBe(true);
    expect(rest.offsets()[0]).toBeCloseTo(0.05);
    expect(rest.corrected([0, 0.525])[1]).toBeCloseTo(0.5);
    expect(rest.settle([0, 0.9])).toBe(true); // ready: a push changes nothing
    expect(rest.offsets()[0]).toBeCloseTo(0.05);
  });
});
