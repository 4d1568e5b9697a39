import { describe, expect, it } from "vitest";
import type { PadSnapshot } from "./gamepad";
import { SampleClock } from "./sampleClock";

const pad = (p: number, timestamp: number, buttons: boolean[] = []): PadSnapshot => ({
  index: 0,
  id: "A",
  mapping: "standard",
  axes: [0, p],
  buttons,
  timestamp,
});

describe("SampleClock", () => {
  it("times a change by the pad's timestamp, however late it is polled, and a steady hold by its start", () => {
    const clock = new SampleClock();
    expect(clock.sample(pad(0, 500), 1000)).toBe(500);
    expect(clock.sample(pad(0.2, 1010), 1090)).toBe(1010); // polled 80 ms late (a busy page)
    expect(clock.sample(pad(0.2, 1010), 1100)).toBe(1010); // the same data: no time passes
    expect(clock.sample(pad(0.2, 1010), 1250)).toBe(1010);
    expect(clock.sample(pad(0, 1140), 1400)).toBe(1140); // the release, at its own time
  });

  it("takes a newer timestamp of unchanged values (a pad that stamps every report)", () => {
    const clock = new SampleClock();
    clock.sample(pad(0.2, 100), 100);
    expect(clock.sample(pad(0.2, 116), 120)).toBe(116);
  });

  it("uses the poll's time for a pad without timestamps (0, or not finite)", () => {
    const clock = new SampleClock();
    expect(clock.sample(pad(0, 0), 1000)).toBe(1000);
    expect(clock.sample(pad(0.2, 0), 1016)).toBe(1016);
    expect(clock.sample(pad(0.2, 0), 1032)).toBe(1016); // steady: the time it began
    expect(clock.sample(pad(0, Number.NaN), 1200)).toBe(1200);
    expect(clock.sample(pad(0, 0, [true]), 1216)).toBe(1216); // a button is a change too
  });

  it("advances by the poll time elapsed when values change under a stalled timestamp", () => {
    const clock = new SampleClock();
    expect(clock.sample(pad(0.2, 5000), 1000)).toBe(5000); // another timebase: only differences count
    expect(clock.sample(pad(0.2, 5000), 1050)).toBe(5000);
    expect(clock.sample(pad(0, 5000), 1130)).toBe(5130); // first polled at 1000, changed by 1130
    expect(clock.sample(pad(0.3, 5200), 1200)).toBe(5200); // the clock runs again
  });

  it("never goes back: an older timestamp of new values adds the poll time instead", () => {
    const clock = new SampleClock();
    clock.sample(pad(0.2, 2000), 2000);
    expect(clock.sample(pad(0, 1500), 2040)).toBe(2040);
    expect(clock.sample(pad(0, 1500), 2100)).toBe(2040);
    expect(clock.sample(pad(0.5, 2010), 2116)).toBe(2040); // a newer timestamp, but time never goes back
    expect(clock.sample(pad(0, 2090), 2130)).toBe(2090);
  });

  it("starts afresh after reset", () => {
    const clock = new SampleClock();
    clock.sample(pad(0.2, 2000), 2000);
    clock.reset();
    expect(clock.sample(pad(0.2, 300), 2100)).toBe(300);
  });
});
