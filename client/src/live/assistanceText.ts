/** The words and numbers of the assistance panel. */
import { clamp01 } from "./interpolate";
import type { InterfaceOutcome } from "./assistance";
import type { Control, JsonObject } from "./protocol";
import { arr, str } from "./renderer";

/** The goals' names in a scene's JSON (`goals[k].name`; null where a goal has none). */
export function goalNames(scene: JsonObject): (string | null)[] {
  return arr(scene, "goals").map((goal) => str(goal, "name") || null);
}

/** Goal `k`'s name, else "goal k+1". */
export function goalName(names: readonly (string | null)[], k: number): string {
  return names[k] || `goal ${k + 1}`;
}

/** A share in [0, 1] as a whole percentage. */
export function percent(share: number): number {
  return Math.round(clamp01(share) * 100);
}

/** A whole percentage as text, "42 %" (a no-break space, so it never wraps apart). */
export function percentLabel(whole: number): string {
  return `${whole}\u00a0%`;
}

/**
 * What the participant calls an interface-level action. With an interface layer the
 * welcome's `control.keys` hold the device's labels ("soft puff", "left switch"), which
 * begin with the action's own name made readable; otherwise that name is used.
 */
export function actionLabel(action: string, keys: Control["keys"]): string {
  const readable = action.replace(/[_-]+/g, " ").trim();
  const labels = new Set(Object.values(keys));
  if (labels.has(readable)) return readable;
  for (const label of labels) if (label.startsWith(`${readable} `)) return label;
  return readable;
}

/** The note flashed when the interface layer changed the participant's action; null when it did not. */
export function interventionNote(outcome: InterfaceOutcome | null, keys: Control["keys"]): string | null {
  if (!outcome) return null;
  if (outcome.reason === "corrected") return `Corrected: ${actionLabel(outcome.phiM, keys)} \u2192 ${actionLabel(outcome.phiOut, keys)}`;
  if (outcome.reason === "filtered") return `Blocked: ${actionLabel(outcome.phiM, keys)}`;
  return null;
}
