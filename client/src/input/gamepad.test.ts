import { afterEach, describe, expect, it, vi } from "vitest";
import { buttonsDown, FAKE_PAD_ID, fakePad, fakePads } from "./fakePad";
import { browserGamepads, GamepadTracker, hasGamepadApi, MAX_AXES, MAX_BUTTONS, sameInput, snapshotOf, type PadSnapshot } from "./gamepad";

afterEach(() => {
  vi.unstubAllGlobals();
});

describe("GamepadTracker", () => {
  it("waits until a pad shows a button press, then keeps it until it disconnects, then adopts a new pad after its press", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    expect(tracker.poll()).toEqual({ kind: "waiting" });
    pads.connect({ id: "A" });
    expect(tracker.poll()).toEqual({ kind: "waiting" }); // at rest: not yet the participant's
    pads.update(0, { buttons: buttonsDown(16, 3) });
    const first = tracker.poll();
    expect(first.kind).toBe("connected");
    if (first.kind === "connected") {
      expect(first.pad).toMatchObject({ index: 0, id: "A", mapping: "standard" });
      expect(first.pad.buttons[3]).toBe(true);
    }
    pads.update(0, { buttons: buttonsDown(16), axes: [0.1, 0, 0, 0] });
    const resting = tracker.poll();
    expect(resting.kind === "connected" && resting.pad.axes[0]).toBe(0.1); // kept at rest
    pads.disconnect(0);
    expect(tracker.poll()).toEqual({ kind: "lost", id: "A" });
    pads.connect({ index: 1, id: "B" });
    expect(tracker.poll()).toEqual({ kind: "lost", id: "A" }); // B at rest
    pads.update(1, { buttons: buttonsDown(16, 0) });
    const second = tracker.poll();
    expect(second.kind === "connected" && second.pad.id).toBe("B");
    expect(second.kind === "connected" && second.pad.index).toBe(1);
  });

  it("adopts a pad that shows activity on an axis only (a pressure adapter without buttons)", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    pads.connect({ axes: [0.4], buttons: [] });
    expect(tracker.poll().kind).toBe("waiting"); // 0.4 is not beyond 0.5
    pads.update(0, { axes: [-0.6] });
    const state = tracker.poll();
    expect(state.kind === "connected" && state.pad.axes).toEqual([-0.6]);
  });

  it("keeps its pad while another pad shows activity", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    pads.connect({ id: "A", buttons: [true] });
    pads.connect({ id: "B" });
    expect(tracker.poll()).toMatchObject({ kind: "connected", pad: { id: "A" } });
    pads.update(0, { buttons: [false] });
    pads.update(1, { buttons: [true] });
    expect(tracker.poll()).toMatchObject({ kind: "connected", pad: { id: "A" } });
  });

  it("loses a pad replaced in its slot by another device, or reported as not connected", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    pads.connect({ id: "A", buttons: [true] });
    tracker.poll();
    pads.disconnect(0);
    pads.connect({ index: 0, id: "C" });
    expect(tracker.poll()).toEqual({ kind: "lost", id: "A" });
    pads.update(0, { id: "A", connected: false, buttons: [true] });
    expect(tracker.poll()).toEqual({ kind: "lost", id: "A" });
    pads.update(0, { connected: true });
    expect(tracker.poll()).toMatchObject({ kind: "connected", pad: { id: "A" } });
  });

  it("adopts another active pad in the very poll that finds its pad gone", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    pads.connect({ id: "A", buttons: [true] });
    tracker.poll();
    pads.disconnect(0);
    pads.connect({ index: 2, id: "B", buttons: [true] });
    expect(tracker.poll()).toMatchObject({ kind: "connected", pad: { id: "B", index: 2 } });
  });

  it("is unsupported without the Gamepad API, and waits again after reset", () => {
    expect(new GamepadTracker(() => [], false).poll()).toEqual({ kind: "unsupported" });
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    pads.connect({ buttons: [true] });
    tracker.poll();
    pads.disconnect(0);
    tracker.poll();
    tracker.reset();
    expect(tracker.poll()).toEqual({ kind: "waiting" });
  });

  it("says unsupported for the browser source where navigator has no getGamepads", () => {
    vi.stubGlobal("navigator", {});
    expect(hasGamepadApi()).toBe(false);
    expect(browserGamepads()).toEqual([]);
    expect(new GamepadTracker().poll()).toEqual({ kind: "unsupported" });
  });
});

describe("browserGamepads", () => {
  it("returns navigator.getGamepads(), or [] when it throws", () => {
    const pad = fakePad();
    vi.stubGlobal("navigator", { getGamepads: () => [pad, null] });
    expect(hasGamepadApi()).toBe(true);
    expect(browserGamepads()).toEqual([pad, null]);
    vi.stubGlobal("navigator", {
      getGamepads: () => {
        throw new DOMException("blocked by permissions policy", "SecurityError");
      },
    });
    expect(browserGamepads()).toEqual([]);
  });
});

describe("snapshotOf", () => {
  it("caps axes and buttons to the protocol's limits and sends a non-finite axis as 0", () => {
    const axes = Array.from({ length: 20 }, (_, i) => i / 100);
    axes[2] = Number.NaN;
    const pad = fakePad({ index: 1, axes, buttons: buttonsDown(40, 0, 31, 35), timestamp: 12.5, mapping: "" });
    const snap = snapshotOf(pad);
    expect(snap.axes).toHaveLength(MAX_AXES);
    expect(snap.axes.slice(0, 4)).toEqual([0, 0.01, 0, 0.03]);
    expect(snap.buttons).toHaveLength(MAX_BUTTONS);
    expect(snap.buttons.filter(Boolean)).toHaveLength(2); // 35 is beyond the cap
    expect(snap).toMatchObject({ index: 1, id: FAKE_PAD_ID, mapping: "", timestamp: 12.5 });
  });

  it("reads an analog button as pressed as the browser reports it", () => {
    expect(snapshotOf(fakePad({ buttons: [0.3, 0.9] })).buttons).toEqual([false, true]);
  });
});

describe("sameInput", () => {
  const snap = (axes: number[], buttons: boolean[]): PadSnapshot => ({
    index: 0,
    id: "A",
    mapping: "standard",
    axes,
    buttons,
    timestamp: 0,
  });

  it("compares axes within epsilon and buttons exactly", () => {
    expect(sameInput(null, null)).toBe(true);
    expect(sameInput(null, snap([0], [false]))).toBe(false);
    expect(sameInput(snap([0], [false]), null)).toBe(false);
    expect(sameInput(snap([0.5, 0], [false]), snap([0.5005, 0], [false]))).toBe(true);
    expect(sameInput(snap([0.5, 0], [false]), snap([0.502, 0], [false]))).toBe(false);
    expect(sameInput(snap([0.5], [false]), snap([0.502], [false]), 0.01)).toBe(true);
    expect(sameInput(snap([0.5], [false]), snap([0.5], [true]))).toBe(false);
    expect(sameInput(snap([0.5], [false]), snap([0.5, 0], [false]))).toBe(false);
    expect(sameInput(snap([0.5], [false]), snap([0.5], [false, false]))).toBe(false);
    expect(sameInput(snap([0.5], [true]), { ...snap([0.5], [true]), timestamp: 99, id: "other" })).toBe(true);
  });
});
