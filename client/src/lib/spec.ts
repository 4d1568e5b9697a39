import type { Question, TrialSpec } from "../api/types";

/** Typed readers for a spec's keys, which arrive as "any key of the file". */

export function str(spec: TrialSpec, key: string): string | null {
  const v = spec[key];
  return typeof v === "string" ? v : null;
}

export function num(spec: TrialSpec, key: string): number | null {
  const v = spec[key];
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

export function bool(spec: TrialSpec, key: string, fallback: boolean): boolean {
  const v = spec[key];
  return typeof v === "boolean" ? v : fallback;
}

function isRecord(v: unknown): v is Record<string, unknown> {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

/** The spec's `questions` (already normalised by the server); malformed entries are dropped. */
export function questionsOf(spec: TrialSpec): Question[] {
  const raw = spec["questions"];
  if (!Array.isArray(raw)) return [];
  return raw.filter(
    (q): q is Question => isRecord(q) && typeof q["id"] === "string" && typeof q["type"] === "string",
  ).map((q) => ({ ...q, text: typeof q.text === "string" ? q.text : "", required: q.required === true }));
}

export function continueLabel(spec: TrialSpec, fallback = "Continue"): string {
  return spec.continueLabel && spec.continueLabel.trim() ? spec.continueLabel : fallback;
}

export function continueMode(spec: TrialSpec): "button" | "anyKey" {
  return spec.continueWith === "anyKey" ? "anyKey" : "button";
}
