/**
 * What a practice prompt's feedback says (Sec. 4.4.2: training comes with feedback, the test
 * with none). Internal model: whether the chosen input does the prompted task, and which
 * input does (f(a)); input distortion: what was measured, and whether it was the action asked.
 */
import { labelOf } from "./calibrationKeys";
import type { PromptedTrial } from "./promptRun";
import { correctAnswer, isCorrect, type Scoring } from "./scoring";

export interface Feedback {
  correct: boolean;
  text: string;
}

/** The feedback on one practice trial; `labels` as served (display text per action name). */
export function feedbackOf(scoring: Scoring, labels: Readonly<Record<string, string>>, trial: PromptedTrial): Feedback {
  const label = (action: string) => labelOf(labels, action);
  const correct = isCorrect(scoring, trial);
  const { prompt, response } = trial;
  if (scoring.protocol === "internal-model") {
    const right = correctAnswer(scoring, prompt);
    const use = right === null ? "no input does it" : `use ${label(right)}`;
    if (correct && response !== null) return { correct, text: `Right: ${label(response)} is how to ${label(prompt)}.` };
    if (response === null) return { correct, text: `Time is up. To ${label(prompt)}, ${use}.` };
    return { correct, text: `Not quite: to ${label(prompt)}, ${use} (not ${label(response)}).` };
  }
  if (response === null) return { correct, text: `Nothing measured in time. You were asked for ${label(prompt)}.` };
  const measured = `We measured: ${label(response)}.`;
  return { correct, text: correct ? `${measured} Right!` : `${measured} You were asked for ${label(prompt)}.` };
}
