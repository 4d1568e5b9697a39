import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { Flash, FLASH_MS } from "./flash";

beforeEach(() => {
  vi.useFakeTimers();
});
afterEach(() => {
  vi.useRealTimers();
});

describe("a flashed note", () => {
  it("stays about 600 ms, then clears itself", () => {
    const changes = vi.fn();
    const flash = new Flash(changes);
    expect(FLASH_MS).toBe(600);
    flash.show("Blocked: hard sip");
    expect(flash.text).toBe("Blocked: hard sip");
    expect(changes).toHaveBeenCalledTimes(1);
    vi.advanceTimersByTime(FLASH_MS - 1);
    expect(flash.text).toBe("Blocked: hard sip");
    vi.advanceTimersByTime(1);
    expect(flash.text).toBeNull();
    expect(changes).toHaveBeenCalledTimes(2);
  });

  it("stays on while the same intervention goes on, and shows a new one at once", () => {
    const changes = vi.fn();
    const flash = new Flash(changes);
    flash.show("Blocked: hard sip");
    vi.advanceTimersByTime(400);
    flash.show("Blocked: hard sip");
    expect(changes).toHaveBeenCalledTimes(1); // nothing visible changed
    vi.advanceTimersByTime(400);
    expect(flash.text).toBe("Blocked: hard sip"); // 800 ms after the first, 400 after the last
    flash.show("Corrected: soft sip \u2192 soft puff");
    expect(flash.text).toBe("Corrected: soft sip \u2192 soft puff");
    vi.advanceTimersByTime(FLASH_MS);
    expect(flash.text).toBeNull();
    expect(changes).toHaveBeenCalledTimes(3);
  });

  it("clears at once on request, and its timer does nothing afterwards", () => {
    const changes = vi.fn();
    const flash = new Flash(changes);
    flash.show("Blocked: hard sip");
    flash.clear();
    expect(flash.text).toBeNull();
    vi.advanceTimersByTime(FLASH_MS * 2);
    expect(changes).toHaveBeenCalledTimes(2);
  });
});
