// @vitest-environment jsdom
import { cleanup, fireEvent, renderHook } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import { InputSender, type InputSocket } from "./inputSender";
import { KeyState } from "./keys";
import { LatencyTracker } from "./latency";
import type { ClientMessage } from "./protocol";
import { useInputFeed } from "./useInputFeed";

afterEach(cleanup);

function sender() {
  const sent: ClientMessage[] = [];
  const socket: InputSocket & { isOpen: boolean } = {
    isOpen: true,
    send: (message) => {
      sent.push(message);
      return true;
    },
  };
  const onSent = vi.fn();
  const input = new InputSender(new KeyState(), null, new LatencyTracker(), onSent);
  input.socket = socket;
  const inputs = () => sent.filter((m) => m.type === "input") as { seq: number; keys: string[] }[];
  return { input, socket, sent, inputs, onSent };
}

describe("InputSender", () => {
  it("sends the held keys while connected, and drops the transitions while not", () => {
    const { input, socket, inputs, onSent } = sender();
    input.keys.down("ArrowRight", performance.now());
    input.send();
    expect(inputs()).toEqual([expect.objectContaining({ seq: 1, keys: ["ArrowRight"] })]);
    expect(onSent).toHaveBeenCalledWith(1);
    expect(input.lastSentAt).not.toBeNull();

    socket.isOpen = false;
    input.keys.up("ArrowRight", performance.now());
    input.send();
    expect(inputs()).toHaveLength(1);
    socket.isOpen = true;
    input.restart();
    expect(input.lastSentAt).toBeNull();
    input.send();
    expect(inputs()[1]).toMatchObject({ keys: [], events: [] }); // the release went while disconnected
  });

  it("presses an on-screen key down and up", () => {
    const { input, inputs } = sender();
    input.press("Enter");
    expect(inputs().map((m) => m.keys)).toEqual([["Enter"], []]);
  });
});

describe("useInputFeed", () => {
  it("listens to the keyboard while running and not after", () => {
    const { input, inputs, sent } = sender();
    const { rerender } = renderHook(({ running }) => useInputFeed(input, { running, gamepad: false }), { initialProps: { running: true } });
    expect(fireEvent.keyDown(window, { key: "ArrowRight" })).toBe(false); // no scrolling
    fireEvent.keyDown(window, { key: "ArrowRight", repeat: true });
    expect(inputs().map((m) => m.keys)).toEqual([["ArrowRight"]]);
    fireEvent.blur(window);
    expect(inputs().map((m) => m.keys)).toEqual([["ArrowRight"], []]);
    Object.defineProperty(document, "visibilityState", { value: "hidden", configurable: true });
    fireEvent(document, new Event("visibilitychange"));
    expect(sent.at(-1)).toEqual({ v: 1, type: "visibility", hidden: true });
    Object.defineProperty(document, "visibilityState", { value: "visible", configurable: true });

    rerender({ running: false });
    const before = sent.length;
    fireEvent.keyDown(window, { key: "ArrowUp" });
    fireEvent(document, new Event("visibilitychange"));
    expect(sent).toHaveLength(before);
  });

  it("re-sends the held input as a heartbeat", () => {
    vi.useFakeTimers({ toFake: ["setInterval", "clearInterval", "performance"] });
    try {
      const { input, inputs } = sender();
      const { unmount } = renderHook(() => useInputFeed(input, { running: true, gamepad: false }));
      fireEvent.keyDown(window, { key: "ArrowRight" });
      vi.advanceTimersByTime(1000);
      const beats = inputs().length;
      expect(beats).toBeGreaterThan(5);
      expect(inputs().at(-1)?.keys).toEqual(["ArrowRight"]);
      unmount();
      vi.advanceTimersByTime(1000);
      expect(inputs()).toHaveLength(beats);
    } finally {
      vi.useRealTimers();
    }
  });
});
