import { describe, expect, it } from "vitest";
import { lerp, lerpAngle, lerpCell, lerpDegrees, SnapshotBuffer } from "./interpolate";

function feed(buffer: SnapshotBuffer<number>, ticks: number[], period = 1 / 60, latencyMs = 5) {
  for (const tick of ticks) {
    const t = tick * period;
    buffer.push({ t, tick, ack: tick, snapshot: tick, arrivedAt: 1000 + t * 1000 + latencyMs });
  }
}

describe("SnapshotBuffer", () => {
  it("draws one tick behind the newest snapshot, between the last two", () => {
    const b = new SnapshotBuffer<number>(1 / 60);
    feed(b, [0, 1, 2, 3]);
    // Right when tick 3 arrived the frame shows tick 2.
    const atArrival = b.sample(1000 + 50 + 5);
    expect(atArrival?.prev.snapshot).toBe(2);
    expect(atArrival?.next.snapshot).toBe(3);
    expect(atArrival?.alpha).toBeCloseTo(0, 6);
    const half = b.sample(1000 + 50 + 5 + 1000 / 120);
    expect(half?.alpha).toBeCloseTo(0.5, 6);
  });

  it("holds the newest snapshot when the next one is late (no extrapolation)", () => {
    const b = new SnapshotBuffer<number>(1 / 60);
    feed(b, [0, 1, 2]);
    const late = b.sample(1000 + 500);
    expect(late).toMatchObject({ prev: { snapshot: 2 }, next: { snapshot: 2 }, alpha: 1 });
  });

  it("is not shaken by a snapshot that arrives late", () => {
    const b = new SnapshotBuffer<number>(1 / 60);
    feed(b, [0, 1, 2, 3]);
    b.push({ t: 4 / 60, tick: 4, ack: 4, snapshot: 4, arrivedAt: 1000 + (4 / 60) * 1000 + 40 });
    // The offset stays with the fastest delivery: at the late arrival we are already near tick 4.
    const s = b.sample(1000 + (4 / 60) * 1000 + 40);
    expect(s?.next.snapshot).toBe(4);
    expect(s?.alpha).toBeGreaterThan(0.9);
  });

  it("starts over when trial time goes backwards", () => {
    const b = new SnapshotBuffer<number>(1 / 60);
    feed(b, [10, 11]);
    b.push({ t: 0.05, tick: 3, ack: 0, snapshot: 3, arrivedAt: 5000 });
    expect(b.size).toBe(1);
    expect(b.sample(5000)).toMatchObject({ next: { snapshot: 3 }, alpha: 1 });
  });

  it("gives the only snapshot before a second one arrives", () => {
    const b = new SnapshotBuffer<number>(1 / 60);
    expect(b.sample(0)).toBeNull();
    feed(b, [0]);
    expect(b.sample(0)).toMatchObject({ prev: { snapshot: 0 }, next: { snapshot: 0 }, alpha: 1 });
  });
});

describe("interpolation helpers", () => {
  it("interpolates numbers and angles the short way round", () => {
    expect(lerp(0, 10, 0.25)).toBe(2.5);
    expect(lerpAngle(Math.PI - 0.1, -Math.PI + 0.1, 0.5)).toBeCloseTo(Math.PI, 9);
    expect(lerpDegrees(350, 10, 0.5)).toBeCloseTo(360, 9);
    expect(lerpDegrees(10, 350, 0.5)).toBeCloseTo(0, 9);
  });

  it("slides a cell one step, but snaps a wrap-around", () => {
    expect(lerpCell(2, 3, 0.5)).toBe(2.5);
    expect(lerpCell(9, 0, 0.3)).toBe(9);
    expect(lerpCell(9, 0, 0.7)).toBe(0);
  });
});
