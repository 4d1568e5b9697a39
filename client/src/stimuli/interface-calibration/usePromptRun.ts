import { useCallback, useEffect, useReducer, useRef } from "react";
import { runReducer, startRun, type RunState } from "./promptRun";

/** The blank between two prompts (ms). */
export const BLANK_MS = 300;

export interface PromptRun {
  state: RunState;
  /** Answers the prompt shown now; ignored in the blank and after the end. */
  answer: (response: string) => void;
}

/**
 * Runs the prompts of `order`: each for at most `timeLimitMs` (then it is recorded as a
 * timeout), with a blank of BLANK_MS before the next. Every timer is cleared on unmount.
 */
export function usePromptRun(order: readonly string[], timeLimitMs: number): PromptRun {
  const [state, dispatch] = useReducer(runReducer, order, startRun);
  const shownAt = useRef(0);
  const { phase, index } = state;

  useEffect(() => {
    if (phase === "prompt") {
      shownAt.current = performance.now();
      const timer = setTimeout(() => dispatch({ type: "answer", index, response: null, rtMs: null }), timeLimitMs);
      return () => clearTimeout(timer);
    }
    if (phase === "blank") {
      const timer = setTimeout(() => dispatch({ type: "next" }), BLANK_MS);
      return () => clearTimeout(timer);
    }
    return undefined;
  }, [phase, index, timeLimitMs]);

  const answer = useCallback(
    (response: string) => {
      if (phase !== "prompt") return;
      dispatch({ type: "answer", index, response, rtMs: Math.round(performance.now() - shownAt.current) });
    },
    [phase, index],
  );

  return { state, answer };
}
