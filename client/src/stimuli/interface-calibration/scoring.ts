/**
 * Which response is right (Sec. 4.4.2), as the server scores it
 * (`InterfaceCalibrationSpec.correct_answer`, `.accuracy`).
 */
import type { PromptedTrial } from "./promptRun";
import type { Protocol } from "./spec";

/** What scoring needs of the spec. */
export interface Scoring {
  protocol: Protocol;
  /** The true mapping f, a -> phi. */
  truth: Readonly<Record<string, string>>;
}

/** The right response to `prompt`: f(a) for the internal model, phi_i itself for the input distortion. */
export function correctAnswer(scoring: Scoring, prompt: string): string | null {
  if (scoring.protocol === "internal-model") return scoring.truth[prompt] ?? null;
  return prompt;
}

/** Whether `trial` was answered right (a timeout never is). */
export function isCorrect(scoring: Scoring, trial: Pick<PromptedTrial, "prompt" | "response">): boolean {
  return trial.response !== null && trial.response === correctAnswer(scoring, trial.prompt);
}

/** The fraction of `trials` answered right; 0 for none. */
export function accuracy(scoring: Scoring, trials: readonly PromptedTrial[]): number {
  if (trials.length === 0) return 0;
  return trials.filter((t) => isCorrect(scoring, t)).length / trials.length;
}
