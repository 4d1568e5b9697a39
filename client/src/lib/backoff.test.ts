import { describe, expect, it } from "vitest";
import { backoffDelayMs, retryUntilAnswered, secondsLeft, type RetryWait } from "./backoff";

describe("backoffDelayMs", () => {
  it("doubles from 1 s up to 15 s", () => {
    expect([0, 1, 2, 3, 4, 5, 10, 100].map((a) => backoffDelayMs(a))).toEqual([1000, 2000, 4000, 8000, 15000, 15000, 15000, 15000]);
  });
  it("treats nonsense attempts as the first", () => {
    expect(backoffDelayMs(-1)).toBe(1000);
    expect(backoffDelayMs(Number.NaN)).toBe(1000);
  });
});

describe("secondsLeft", () => {
  it("rounds up and never goes below zero", () => {
    expect(secondsLeft(10_000, 8_100)).toBe(2);
    expect(secondsLeft(10_000, 10_500)).toBe(0);
  });
});

class Transient extends Error {}

describe("retryUntilAnswered", () => {
  it("retries retryable failures with the backoff delays until it succeeds", async () => {
    let calls = 0;
    const slept: number[] = [];
    const waits: Array<RetryWait | null> = [];
    const result = await retryUntilAnswered(
      async () => {
        calls += 1;
        if (calls < 4) throw new Transient("down");
        return "ok";
      },
      { isRetryable: (e) => e instanceof Transient, sleep: async (ms) => void slept.push(ms), onWait: (w) => waits.push(w), now: () => 0 },
    );
    expect(result).toBe("ok");
    expect(calls).toBe(4);
    expect(slept).toEqual([1000, 2000, 4000]);
    expect(waits.filter((w) => w !== null).map((w) => w?.deadline)).toEqual([1000, 2000, 4000]);
    expect(waits.at(-1)).toBeNull();
  });

  it("gives up at once on an error that is not retryable", async () => {
    let calls = 0;
    await expect(
      retryUntilAnswered(
        async () => {
          calls += 1;
          throw new Error("422");
        },
        { isRetryable: (e) => e instanceof Transient, sleep: async () => undefined },
      ),
    ).rejects.toThrow("422");
    expect(calls).toBe(1);
  });

  it("stops when cancelled", async () => {
    let calls = 0;
    let cancelled = false;
    await expect(
      retryUntilAnswered(
        async () => {
          calls += 1;
          throw new Transient("down");
        },
        {
          isRetryable: () => true,
          sleep: async () => {
            cancelled = true;
          },
          cancelled: () => cancelled,
        },
      ),
    ).rejects.toThrow("down");
    expect(calls).toBe(1);
  });
});
