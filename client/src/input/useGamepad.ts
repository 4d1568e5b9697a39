/**
 * `useGamepad`: polls the participant's pad on every animation frame.
 *
 * Why requestAnimationFrame only, and no timer beside it: a browser throttles or pauses rAF
 * when the tab is hidden or the page is in the background, and a hidden tab stops the robot
 * anyway (the live trial sends `visibility`). When rAF merely runs slowly (a low-power mode at
 * 30 Hz, a busy main thread), the live trial's own heartbeat re-sends its latest input at least
 * every 100 ms, so the server never sees the 250 ms gap that would make the input stale; the
 * samples are then as fresh as the frames, which is all the screen shows too.
 */

import { useEffect, useRef, useState } from "react";
import { pageTracker, type GamepadTracker, type PadState } from "./gamepad";

/** Animation frames: the browser's by default, a manual scheduler in tests. */
export interface FrameSource {
  request(callback: () => void): number;
  cancel(handle: number): void;
}

/** `requestAnimationFrame`, or nothing where there is none (a test without a DOM). */
export const browserFrames: FrameSource = {
  request: (callback) => (typeof requestAnimationFrame === "function" ? requestAnimationFrame(() => callback()) : 0),
  cancel: (handle) => {
    if (typeof cancelAnimationFrame === "function") cancelAnimationFrame(handle);
  },
};

/** What changes the coarse state: the kind and which pad. */
function coarseKey(state: PadState): string {
  if (state.kind === "connected") return `connected:${state.pad.index}:${state.pad.id}`;
  if (state.kind === "lost") return `lost:${state.id}`;
  return state.kind;
}

/**
 * Polls a `GamepadTracker` on every animation frame while `enabled`, calling `onPoll(state,
 * now)` each frame (`now`: `performance.now()`) with the full state, axes and buttons
 * included. `onPoll` is read through a ref, so a new callback each render does not restart the
 * loop. `gamepadconnected`/`gamepaddisconnected` poll at once.
 *
 * Returns the coarse state and re-renders only when its kind or its pad (index and id)
 * changes: a `connected` state's snapshot is the one of that moment, not the live values.
 * While not `enabled` it keeps the last state and does not poll. `tracker` defaults to the
 * page's (`pageTracker`), so the pad adopted in one trial is polled in the next; `frames` is
 * for tests.
 */
export function useGamepad(
  enabled: boolean,
  onPoll: (state: PadState, now: number) => void,
  tracker: GamepadTracker = pageTracker(),
  frames: FrameSource = browserFrames,
): PadState {
  const [state, setState] = useState<PadState>(() => (tracker.supported ? { kind: "waiting" } : { kind: "unsupported" }));
  const onPollRef = useRef(onPoll);
  const keyRef = useRef(coarseKey(state));

  useEffect(() => {
    onPollRef.current = onPoll;
  }, [onPoll]);

  useEffect(() => {
    if (!enabled) return undefined;
    let handle: number | null = null;
    const poll = () => {
      const next = tracker.poll();
      onPollRef.current(next, performance.now());
      const key = coarseKey(next);
      if (key !== keyRef.current) {
        keyRef.current = key;
        setState(next);
      }
    };
    const frame = () => {
      poll();
      handle = frames.request(frame);
    };
    handle = frames.request(frame);
    const hasWindow = typeof window !== "undefined";
    if (hasWindow) {
      window.addEventListener("gamepadconnected", poll);
      window.addEventListener("gamepaddisconnected", poll);
    }
    return () => {
      if (handle !== null) frames.cancel(handle);
      if (hasWindow) {
        window.removeEventListener("gamepadconnected", poll);
        window.removeEventListener("gamepaddisconnected", poll);
      }
    };
  }, [enabled, tracker, frames]);

  return state;
}
