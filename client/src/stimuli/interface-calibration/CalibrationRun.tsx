import { useCallback, useEffect, useLayoutEffect, useRef, type ReactNode } from "react";
import { ActionGlyph } from "./ActionGlyph";
import { labelOf } from "./calibrationKeys";
import { ChoiceButtons } from "./ChoiceButtons";
import { Countdown } from "./Countdown";
import type { DeviceAnswers } from "./deviceAnswers";
import type { Feedback } from "./feedback";
import type { PromptedTrial } from "./promptRun";
import type { CalibrationSpec } from "./spec";
import { useAnswerWindow } from "./useAnswerWindow";
import { usePromptRun } from "./usePromptRun";
import { useRunKeys } from "./useRunKeys";

interface CalibrationRunProps {
  spec: CalibrationSpec;
  /** Every prompt of the run, in the order shown. */
  order: readonly string[];
  /** Unique per run: the device windows are `<runId>:<index>`. */
  runId: string;
  /** The progress line of prompt i (0-based), "Prompt 3 of 24". */
  progress: (index: number) => string;
  /** Training: the feedback on each answer; absent in the test (no feedback). */
  feedback?: ((trial: PromptedTrial) => Feedback) | undefined;
  answers: DeviceAnswers | null;
  /** Shown under the prompt (the live device signal in the input-distortion training). */
  signal?: ReactNode;
  onFinished: (trials: PromptedTrial[]) => void;
}

/**
 * The prompts one at a time, each with its countdown; internal-model adds the answer buttons.
 * Answers: the buttons, the device's keys, and the gamepad device (`DeviceAnswers`' rule).
 */
export function CalibrationRun({ spec, order, runId, progress, feedback, answers, signal, onFinished }: CalibrationRunProps) {
  const takeSamples = useCallback(() => answers?.takeSamples(), [answers]);
  const { state, answer } = usePromptRun(order, spec.timeLimit * 1000, { feedback: feedback !== undefined, takeSamples });
  useRunKeys(spec.keys, spec.choices, answer);
  const showing = state.phase === "prompt";
  useAnswerWindow(answers, showing ? `${runId}:${state.index}` : null, answer);
  const stageRef = useRef<HTMLDivElement | null>(null);
  const finished = useRef(onFinished);
  useEffect(() => {
    finished.current = onFinished;
  }, [onFinished]);

  // Focus leaves the button that started the run (which is gone); Tab goes on from here to the answers.
  useLayoutEffect(() => stageRef.current?.focus({ preventScroll: true }), []);

  useEffect(() => {
    if (state.phase === "finished") finished.current([...state.trials]);
  }, [state.phase, state.trials]);

  const prompt = state.order[state.index] ?? "";
  const internal = spec.protocol === "internal-model";
  const last = state.trials.at(-1);
  const said = state.phase === "feedback" && feedback !== undefined && last !== undefined ? feedback(last) : null;
  return (
    <div
      ref={stageRef}
      tabIndex={-1}
      className="calibration-stage"
      data-testid="calibration-stage"
      data-phase={state.phase}
      data-mode={feedback ? "training" : "test"}
    >
      <p className="calibration-progress" data-testid="calibration-progress">
        {progress(Math.min(state.index, Math.max(0, order.length - 1)))}
      </p>
      <div className="calibration-prompt-box" aria-live="polite">
        {showing ? (
          <>
            <p className="calibration-lead">{internal ? "Which input does this?" : "Do this now:"}</p>
            {internal ? <ActionGlyph action={prompt} label={labelOf(spec.labels, prompt)} /> : null}
            <p className="calibration-prompt" data-testid="calibration-prompt" data-prompt={prompt} data-index={state.index}>
              {labelOf(spec.labels, prompt)}
            </p>
          </>
        ) : null}
        {said !== null ? (
          <p className="calibration-feedback" data-testid="calibration-feedback" data-correct={said.correct}>
            {said.text}
          </p>
        ) : null}
      </div>
      <div className="calibration-countdown-slot">{showing ? <Countdown key={state.index} seconds={spec.timeLimit} /> : null}</div>
      {signal}
      {internal ? (
        <ChoiceButtons choices={spec.choices} labels={spec.labels} keys={spec.keys} waiting={!showing} onChoice={answer} />
      ) : null}
    </div>
  );
}
