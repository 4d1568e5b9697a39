import type { Question, QuestionsSpec, TrialSpec } from "../api/types";

/** A label of the spec, or `fallback` when the researcher left it blank. */
export function labelOr(label: string | undefined, fallback: string): string {
  return label?.trim() ? label : fallback;
}

/** The label of a spec's continue button (`continueLabel`, "Continue" when blank). */
export function continueLabel(spec: TrialSpec, fallback = "Continue"): string {
  return labelOr(spec.continueLabel, fallback);
}

const NO_QUESTIONS: readonly Question[] = [];

/** The spec's questions (the server always sends the list; one empty array for all specs without). */
export function questionsOf(spec: QuestionsSpec): readonly Question[] {
  return spec.questions ?? NO_QUESTIONS;
}

/** A key of the experiment file that the server's spec model does not declare (passed through as is). */
export function passthroughText(spec: TrialSpec, key: string): string | null {
  const v = spec[key];
  return typeof v === "string" ? v : null;
}
