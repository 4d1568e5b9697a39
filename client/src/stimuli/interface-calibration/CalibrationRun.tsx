import { useEffect, useLayoutEffect, useRef } from "react";
import { labelOf } from "./calibrationKeys";
import { ChoiceButtons } from "./ChoiceButtons";
import { Countdown } from "./Countdown";
import type { PromptedTrial } from "./promptRun";
import type { CalibrationSpec } from "./spec";
import { usePromptRun } from "./usePromptRun";
import { useRunKeys } from "./useRunKeys";

interface CalibrationRunProps {
  spec: CalibrationSpec;
  /** Every prompt of every block, in the order shown. */
  order: readonly string[];
  onFinished: (trials: PromptedTrial[]) => void;
}

/** The prompts one at a time, each with its countdown; internal-model adds the answer buttons. */
export function CalibrationRun({ spec, order, onFinished }: CalibrationRunProps) {
  const { state, answer } = usePromptRun(order, spec.timeLimit * 1000);
  useRunKeys(spec.keys, spec.choices, answer);
  const stageRef = useRef<HTMLDivElement | null>(null);
  const finished = useRef(onFinished);
  finished.current = onFinished;

  // Focus leaves the Start button (which is gone); Tab goes on from here to the answers.
  useLayoutEffect(() => stageRef.current?.focus({ preventScroll: true }), []);

  useEffect(() => {
    if (state.phase === "finished") finished.current([...state.trials]);
  }, [state.phase, state.trials]);

  const showing = state.phase === "prompt";
  const prompt = state.order[state.index] ?? "";
  const internal = spec.protocol === "internal-model";
  return (
    <div ref={stageRef} tabIndex={-1} className="calibration-stage" data-testid="calibration-stage" data-phase={state.phase}>
      <p className="calibration-progress" data-testid="calibration-progress">
        Prompt {Math.min(state.index + 1, order.length)} of {order.length}
      </p>
      <div className="calibration-prompt-box" aria-live="polite">
        {showing ? (
          <>
            <p className="calibration-lead">{internal ? "Which input does this?" : "Do this now:"}</p>
            <p className="calibration-prompt" data-testid="calibration-prompt" data-prompt={prompt} data-index={state.index}>
              {labelOf(spec.labels, prompt)}
            </p>
          </>
        ) : null}
      </div>
      <div className="calibration-countdown-slot">{showing ? <Countdown key={state.index} seconds={spec.timeLimit} /> : null}</div>
      {internal ? <ChoiceButtons choices={spec.choices} labels={spec.labels} keys={spec.keys} waiting={!showing} onChoice={answer} /> : null}
    </div>
  );
}
