import { useCallback, useEffect, useRef, useState } from "react";
import { sameInput, type GamepadTracker, type PadState } from "../../input/gamepad";
import { useGamepad } from "../../input/useGamepad";
import { DeviceAnswers } from "./deviceAnswers";
import type { PadDevice } from "./spec";

/** The pad as the live signal shows it, and the action it produces now. */
export interface LiveSignal {
  state: PadState;
  level: string;
}

export interface CalibrationDevice {
  /** The answers of the device, or null without a gamepad device. */
  answers: DeviceAnswers | null;
  /** The pad's coarse state (`useGamepad`). */
  pad: PadState;
  /** The live values while `live`, else null. */
  live: LiveSignal | null;
}

function sameSignal(a: LiveSignal, b: LiveSignal): boolean {
  if (a.level !== b.level || a.state.kind !== b.state.kind) return false;
  return a.state.kind !== "connected" || (b.state.kind === "connected" && sameInput(a.state.pad, b.state.pad));
}

/**
 * Polls the trial's gamepad device (`spec` null: none) on every frame for the whole trial, so
 * its breaths and presses are followed across stages, and feeds `DeviceAnswers`. While `live`
 * (the input-distortion training) every change of the pad re-renders, for `DeviceSignal`.
 * `tracker`: the page's by default (`useGamepad`), a fake in tests.
 */
export function useCalibrationDevice(spec: PadDevice | null, live: boolean, tracker?: GamepadTracker): CalibrationDevice {
  const [answers] = useState(() => (spec === null ? null : new DeviceAnswers(spec)));
  const [shown, setShown] = useState<LiveSignal | null>(null);
  const liveRef = useRef(live);
  useEffect(() => {
    liveRef.current = live;
  }, [live]);

  const onPoll = useCallback(
    (state: PadState, now: number) => {
      if (answers === null) return;
      answers.poll(state, now);
      if (!liveRef.current) return;
      const next = { state, level: answers.level };
      setShown((previous) => (previous !== null && sameSignal(previous, next) ? previous : next));
    },
    [answers],
  );
  const pad = useGamepad(answers !== null, onPoll, tracker);
  return { answers, pad, live: live ? (shown ?? { state: pad, level: "none" }) : null };
}
