import type { ErrorItem, JsonValue, Question } from "../api/types";

/**
 * What a question's input holds while the participant edits it:
 * text/textarea/number/dropdown → string ("" = no answer; number keeps the typed text),
 * slider → number, single → string | null, multiple → string[],
 * likert → number | null, likert-matrix → {item_id: number}.
 */
export type DraftValue = string | number | null | string[] | Record<string, number>;
export type Drafts = Record<string, DraftValue>;
export type AnswerErrors = Record<string, string>;

export const DEFAULT_LIKERT_POINTS = 5;

export function likertPoints(q: Question): number {
  const p = q.points;
  return typeof p === "number" && Number.isInteger(p) && p >= 2 ? p : DEFAULT_LIKERT_POINTS;
}

export function sliderBounds(q: Question): { min: number; max: number; step: number } {
  const min = typeof q.min === "number" ? q.min : 0;
  const max = typeof q.max === "number" && q.max >= min ? q.max : Math.max(min, 100);
  const step = typeof q.step === "number" && q.step > 0 ? q.step : 1;
  return { min, max, step };
}

/** A slider starts at `initial` (kept within bounds), else in the middle of its range. */
export function sliderInitial(q: Question): number {
  const { min, max, step } = sliderBounds(q);
  if (typeof q.initial === "number" && Number.isFinite(q.initial)) {
    return Math.min(max, Math.max(min, q.initial));
  }
  const mid = min + Math.round((max - min) / 2 / step) * step;
  return Math.min(max, mid);
}

/**
 * A slider that must be moved or set before it counts as answered (jsPsych's
 * `require_movement`): `requireMovement`, by default the slider's `required`.
 */
export function requiresMovement(q: Question): boolean {
  if (q.type !== "slider") return false;
  return typeof q.requireMovement === "boolean" ? q.requireMovement : q.required !== false;
}

/** Required sliders the participant has not moved or set yet (they block the way on). */
export function unmovedSliders(questions: readonly Question[], drafts: Drafts): Question[] {
  return questions.filter((q) => q.required !== false && requiresMovement(q) && typeof drafts[q.id] !== "number");
}

/** The way on's hint while sliders are untouched: names the first, counts the rest. */
export function unmovedHint(unmoved: readonly Question[]): string | null {
  const first = unmoved[0];
  if (first === undefined) return null;
  const name = first.text.trim() ? `“${first.text.trim()}”` : "the slider";
  if (unmoved.length === 1) return `To continue, move or click the slider ${name}.`;
  const rest = unmoved.length - 1;
  return `To continue, move or click each slider: ${name} and ${rest} more ${rest === 1 ? "slider" : "sliders"} still need an answer.`;
}

export function initialDraft(q: Question): DraftValue {
  switch (q.type) {
    case "slider":
      // An untouched slider that must be moved has no value yet (it shows its start).
      return requiresMovement(q) ? null : sliderInitial(q);
    case "multiple":
      return [];
    case "single":
    case "likert":
      return null;
    case "likert-matrix":
      return {};
    default:
      return "";
  }
}

export function initialDrafts(questions: readonly Question[]): Drafts {
  const out: Drafts = {};
  for (const q of questions) out[q.id] = initialDraft(q);
  return out;
}

function isStringArray(v: DraftValue | undefined): v is string[] {
  return Array.isArray(v);
}

function isMatrix(v: DraftValue | undefined): v is Record<string, number> {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

/** A number typed into a `number` question, or null when there is none (or it is not a number). */
export function parseNumber(raw: string): number | null {
  const text = raw.trim().replace(",", ".");
  if (text === "") return null;
  const n = Number(text);
  return Number.isFinite(n) ? n : null;
}

/** True when the participant gave (some) answer to the question. */
export function isAnswered(q: Question, value: DraftValue | undefined): boolean {
  switch (q.type) {
    case "slider":
      return typeof value === "number";
    case "multiple":
      return isStringArray(value) && value.length > 0;
    case "single":
    case "likert":
      return value !== null && value !== undefined && value !== "";
    case "likert-matrix":
      return isMatrix(value) && Object.keys(value).length > 0;
    default:
      return typeof value === "string" ? value.trim() !== "" : typeof value === "number";
  }
}

function rangeText(min: number | null | undefined, max: number | null | undefined): string {
  const hasMin = typeof min === "number";
  const hasMax = typeof max === "number";
  if (hasMin && hasMax) return `between ${min} and ${max}`;
  if (hasMin) return `of at least ${min}`;
  return `of at most ${max}`;
}

/** The problem with one question's answer, or null when it is fine. */
export function validateQuestion(q: Question, value: DraftValue | undefined): string | null {
  if (!isAnswered(q, value)) {
    if (!q.required) return null;
    if (q.type === "multiple") return "Please choose at least one option.";
    if (q.type === "likert-matrix") return "Please answer every row.";
    if (q.type === "slider") return "Please move or click the slider to give your answer.";
    if (["single", "dropdown", "likert"].includes(q.type)) return "Please choose an answer.";
    return "Please answer this question.";
  }
  const options = q.options ?? [];
  switch (q.type) {
    case "number": {
      const n = parseNumber(typeof value === "string" ? value : String(value));
      if (n === null) return "Please enter a number.";
      if ((typeof q.min === "number" && n < q.min) || (typeof q.max === "number" && n > q.max)) {
        return `Please enter a number ${rangeText(q.min, q.max)}.`;
      }
      return null;
    }
    case "slider": {
      const { min, max } = sliderBounds(q);
      return typeof value === "number" && value >= min && value <= max ? null : `Please choose a value ${rangeText(min, max)}.`;
    }
    case "dropdown":
    case "single":
      return typeof value === "string" && options.includes(value) ? null : "Please choose one of the options.";
    case "multiple":
      return isStringArray(value) && value.every((v) => options.includes(v)) ? null : "Please choose among the options.";
    case "likert": {
      const points = likertPoints(q);
      return typeof value === "number" && Number.isInteger(value) && value >= 1 && value <= points
        ? null
        : "Please choose a point on the scale.";
    }
    case "likert-matrix": {
      const items = q.items ?? [];
      const matrix = isMatrix(value) ? value : {};
      const points = likertPoints(q);
      const bad = Object.values(matrix).some((v) => !Number.isInteger(v) || v < 1 || v > points);
      if (bad) return "Please choose a point on the scale in every row.";
      // A required grid needs every row; an optional one may be answered in part.
      const missing = items.filter((item) => typeof matrix[item.id] !== "number");
      return q.required && missing.length > 0 ? "Please answer every row." : null;
    }
    default:
      return null;
  }
}

export function validateAnswers(questions: readonly Question[], drafts: Drafts): AnswerErrors {
  const errors: AnswerErrors = {};
  for (const q of questions) {
    const problem = validateQuestion(q, drafts[q.id]);
    if (problem) errors[q.id] = problem;
  }
  return errors;
}

/** The id of the first question (in order) that has a problem. */
export function firstInvalid(questions: readonly Question[], errors: AnswerErrors): string | null {
  return questions.find((q) => errors[q.id] !== undefined)?.id ?? null;
}

/** One question's answer value as the contract wants it, or undefined when unanswered. */
export function shapeAnswer(q: Question, value: DraftValue | undefined): JsonValue | undefined {
  if (!isAnswered(q, value)) return undefined;
  switch (q.type) {
    case "number":
      return parseNumber(typeof value === "string" ? value : String(value)) ?? undefined;
    case "slider":
    case "likert":
      return typeof value === "number" ? value : undefined;
    case "multiple": {
      if (!isStringArray(value)) return undefined;
      // Distinct, in the order the options are offered.
      const chosen = new Set(value);
      const ordered = (q.options ?? []).filter((o) => chosen.has(o));
      return ordered.length > 0 ? ordered : undefined;
    }
    case "likert-matrix": {
      if (!isMatrix(value)) return undefined;
      const out: Record<string, JsonValue> = {};
      for (const item of q.items ?? []) {
        const v = value[item.id];
        if (typeof v === "number") out[item.id] = v;
      }
      return out;
    }
    case "text":
    case "textarea":
      return typeof value === "string" ? value : undefined;
    default:
      return typeof value === "string" || typeof value === "number" ? value : undefined;
  }
}

/** `{"answers": …}`'s object: unanswered optional questions are left out. */
export function shapeAnswers(questions: readonly Question[], drafts: Drafts): Record<string, JsonValue> {
  const out: Record<string, JsonValue> = {};
  for (const q of questions) {
    const v = shapeAnswer(q, drafts[q.id]);
    if (v !== undefined) out[q.id] = v;
  }
  return out;
}

/**
 * Server errors (`errors[].path` like `response.answers.q3` or
 * `response.answers.grid.row1`) attached to the question they name.
 */
export function serverErrorsByQuestion(questions: readonly Question[], errors: readonly ErrorItem[]): AnswerErrors {
  const ids = new Set(questions.map((q) => q.id));
  const out: AnswerErrors = {};
  for (const e of errors) {
    const m = /^(?:response\.)?answers\.(.+)$/.exec(e.path);
    if (!m || m[1] === undefined) continue;
    const rest = m[1];
    // Question ids may contain dots: take the longest known id that prefixes the path.
    let id: string | null = null;
    for (const candidate of ids) {
      if ((rest === candidate || rest.startsWith(`${candidate}.`)) && (id === null || candidate.length > id.length)) {
        id = candidate;
      }
    }
    if (id !== null && out[id] === undefined) out[id] = e.message || "This answer was not accepted.";
  }
  return out;
}
