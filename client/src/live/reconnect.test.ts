import { describe, expect, it } from "vitest";
import { closeOutcome, RECONNECT_MAX_MS, reconnectDelayMs } from "./reconnect";

describe("closeOutcome", () => {
  it("reconnects after anything but the protocol's final codes", () => {
    expect(closeOutcome(1000, false)).toBe("finished");
    expect(closeOutcome(4401, false)).toBe("unauthorized");
    expect(closeOutcome(4404, false)).toBe("not_current");
    expect(closeOutcome(4409, false)).toBe("replaced");
    for (const code of [1001, 1006, 1009, 1011, 1012, 4400, 4429]) expect(closeOutcome(code, false)).toBe("reconnect");
  });
  it("stops on 1011 that an error explained (the trial failed), and only then", () => {
    expect(closeOutcome(1011, false, true)).toBe("failed");
    expect(closeOutcome(1011, false, false)).toBe("reconnect");
    expect(closeOutcome(1006, false, true)).toBe("reconnect");
  });
  it("is finished once done came, whatever the code", () => {
    expect(closeOutcome(1006, true)).toBe("finished");
  });
});

describe("reconnectDelayMs", () => {
  it("doubles from 250 ms up to 5 s", () => {
    const mid = () => 0.5; // no jitter
    expect([0, 1, 2, 3, 4, 5, 6, 20].map((a) => reconnectDelayMs(a, mid))).toEqual([250, 500, 1000, 2000, 4000, 5000, 5000, 5000]);
  });
  it("spreads by at most 20 %", () => {
    expect(reconnectDelayMs(0, () => 0)).toBe(200);
    expect(reconnectDelayMs(0, () => 0.999999)).toBe(300);
    expect(reconnectDelayMs(50, () => 0.999999)).toBeLessThanOrEqual(RECONNECT_MAX_MS * 1.2);
    expect(reconnectDelayMs(-1, () => 0.5)).toBe(250);
  });
});
