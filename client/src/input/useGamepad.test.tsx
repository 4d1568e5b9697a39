// @vitest-environment jsdom
import { act, cleanup, renderHook } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import { manualFrames } from "../test/manualFrames";
import { buttonsDown, fakePads } from "./fakePad";
import { GamepadTracker, type PadState } from "./gamepad";
import { useGamepad } from "./useGamepad";

afterEach(cleanup);

function setup(enabled = true) {
  const pads = fakePads();
  const tracker = new GamepadTracker(pads.source);
  const frames = manualFrames();
  const polls: PadState[] = [];
  let renders = 0;
  const onPoll = vi.fn((state: PadState, now: number) => {
    expect(typeof now).toBe("number");
    polls.push(state);
  });
  const hook = renderHook(
    ({ on, callback }: { on: boolean; callback: (s: PadState, now: number) => void }) => {
      renders += 1;
      return useGamepad(on, callback, tracker, frames);
    },
    { initialProps: { on: enabled, callback: onPoll } },
  );
  const frame = () => act(() => frames.run());
  return { pads, frames, polls, onPoll, hook, frame, renders: () => renders };
}

describe("useGamepad", () => {
  it("polls every frame, re-rendering only when the kind or the pad changes", () => {
    const { pads, polls, hook, frame, renders } = setup();
    expect(hook.result.current).toEqual({ kind: "waiting" });
    frame();
    expect(polls).toEqual([{ kind: "waiting" }]);
    pads.connect({ id: "A", buttons: buttonsDown(4, 0) });
    frame();
    expect(hook.result.current).toMatchObject({ kind: "connected", pad: { id: "A" } });
    const afterAdoption = renders();
    for (let i = 1; i <= 5; i++) {
      pads.update(0, { axes: [i / 10, 0, 0, 0], buttons: buttonsDown(4, i % 2) });
      frame();
    }
    expect(polls).toHaveLength(7);
    const last = polls.at(-1);
    expect(last?.kind === "connected" && last.pad.axes[0]).toBe(0.5); // onPoll gets the live values
    expect(renders()).toBe(afterAdoption); // the coarse state did not change
    pads.disconnect(0);
    frame();
    expect(hook.result.current).toEqual({ kind: "lost", id: "A" });
    expect(renders()).toBe(afterAdoption + 1);
  });

  it("does not poll while disabled, and stops on unmount", () => {
    const { frames, onPoll, hook, frame } = setup(false);
    frame();
    expect(onPoll).not.toHaveBeenCalled();
    expect(frames.pending).toBe(0);
    hook.rerender({ on: true, callback: onPoll });
    expect(frames.pending).toBe(1);
    frame();
    expect(onPoll).toHaveBeenCalledTimes(1);
    hook.unmount();
    expect(frames.pending).toBe(0);
  });

  it("reads the callback through a ref: a new one does not restart the loop", () => {
    const { frames, onPoll, hook, frame } = setup();
    const cancel = vi.spyOn(frames, "cancel");
    const other = vi.fn();
    hook.rerender({ on: true, callback: other });
    frame();
    expect(cancel).not.toHaveBeenCalled();
    expect(onPoll).not.toHaveBeenCalled();
    expect(other).toHaveBeenCalledTimes(1);
  });

  it("polls at once on gamepadconnected and gamepaddisconnected", () => {
    const { pads, onPoll, hook } = setup();
    pads.connect({ id: "A", buttons: [true] });
    act(() => {
      window.dispatchEvent(new Event("gamepadconnected"));
    });
    expect(onPoll).toHaveBeenCalledTimes(1);
    expect(hook.result.current).toMatchObject({ kind: "connected" });
    pads.disconnect(0);
    act(() => {
      window.dispatchEvent(new Event("gamepaddisconnected"));
    });
    expect(hook.result.current).toEqual({ kind: "lost", id: "A" });
    hook.unmount();
    act(() => {
      window.dispatchEvent(new Event("gamepadconnected"));
    });
    expect(onPoll).toHaveBeenCalledTimes(2);
  });
});
