import { useCallback, useEffect, useLayoutEffect, useReducer, useRef } from "react";
import { runReducer, startRun, type RunState } from "./promptRun";

/** The blank between two test prompts (ms). */
export const BLANK_MS = 300;
/** How long a practice prompt's feedback stays before the next prompt (ms). */
export const FEEDBACK_MS = 2500;

export interface PromptRun {
  state: RunState;
  /** Answers the prompt shown now; ignored in the pause and after the end. */
  answer: (response: string) => void;
}

export interface PromptRunOptions {
  /** Training: every answer is followed by FEEDBACK_MS of feedback. */
  feedback?: boolean;
  /** The device's samples of the prompt shown, taken when it is answered or runs out. */
  takeSamples?: () => number[] | undefined;
}

/**
 * Runs the prompts of `order`: each for at most `timeLimitMs` (then it is recorded as a
 * timeout), with a pause before the next: BLANK_MS in the test, FEEDBACK_MS in training.
 * A response time runs from the commit that put the prompt in the page (a layout effect, not
 * the later passive one, which a busy page may run a frame or more after it was shown).
 * Every timer is cleared on unmount.
 */
export function usePromptRun(order: readonly string[], timeLimitMs: number, options: PromptRunOptions = {}): PromptRun {
  const [state, dispatch] = useReducer(runReducer, { order, feedback: options.feedback ?? false }, startRun);
  const shownAt = useRef(0);
  const take = useRef(options.takeSamples);
  useEffect(() => {
    take.current = options.takeSamples;
  }, [options.takeSamples]);
  const { phase, index } = state;

  // biome-ignore lint/correctness/useExhaustiveDependencies: `index` is a trigger: each new prompt is timed from when it shows, even when the phase stays "prompt".
  useLayoutEffect(() => {
    if (phase === "prompt") shownAt.current = performance.now();
  }, [phase, index]);

  useEffect(() => {
    if (phase === "prompt") {
      const timer = setTimeout(
        () => dispatch({ type: "answer", index, response: null, rtMs: null, samples: take.current?.() }),
        timeLimitMs,
      );
      return () => clearTimeout(timer);
    }
    if (phase === "blank" || phase === "feedback") {
      const timer = setTimeout(() => dispatch({ type: "next" }), phase === "blank" ? BLANK_MS : FEEDBACK_MS);
      return () => clearTimeout(timer);
    }
    return undefined;
  }, [phase, index, timeLimitMs]);

  const answer = useCallback(
    (response: string) => {
      if (phase !== "prompt") return;
      dispatch({ type: "answer", index, response, rtMs: Math.round(performance.now() - shownAt.current), samples: take.current?.() });
    },
    [phase, index],
  );

  return { state, answer };
}
