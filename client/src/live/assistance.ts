/**
 * What a shared-control trial's snapshot tells the participant's screen about the robot's
 * assistance (docs/shared-control.md; server/services/live/loop.py `_shown`): the belief over
 * the goals, the inferred goal g* and the blending weight alpha, with chapter 4's interface
 * layer what became of the measured interface-level action, and with chapter 6's turn taking
 * whose turn it is.
 */
import { clamp01 } from "./interpolate";
import { isRecord } from "../lib/records";
import { parseTurn, type TurnState } from "./turn";

/** What Algorithm 2 made of this tick's measured action phi_m (`reason`: agrees, corrected, filtered, ...). */
export interface InterfaceOutcome {
  phiM: string;
  phiOut: string;
  reason: string;
}

export interface ShownAssistance {
  /** p(g) per goal, summing to 1. */
  belief: number[];
  /** g*, 0-based. */
  inferredGoal: number;
  /** The autonomy's share of the command, in [0, 1]. */
  alpha: number;
  interface: InterfaceOutcome | null;
  /** Chapter 6: whose turn it is; null without turn taking. */
  turn: TurnState | null;
}

function finite(value: unknown): value is number {
  return typeof value === "number" && Number.isFinite(value);
}

function interfaceOutcome(value: unknown): InterfaceOutcome | null {
  if (!isRecord(value)) return null;
  const { phi_m: phiM, phi_out: phiOut, reason } = value;
  if (typeof phiM !== "string" || typeof phiOut !== "string" || typeof reason !== "string") return null;
  return { phiM, phiOut, reason };
}

/** A snapshot's `assistance`, or null if it has none (or none that can be shown). */
export function parseShownAssistance(json: unknown): ShownAssistance | null {
  if (!isRecord(json)) return null;
  const { belief, inferred_goal: inferredGoal, alpha } = json;
  if (!Array.isArray(belief) || !belief.every(finite) || !finite(inferredGoal) || !finite(alpha)) return null;
  if (!Number.isInteger(inferredGoal) || inferredGoal < 0 || inferredGoal >= belief.length) return null;
  return { belief, inferredGoal, alpha: clamp01(alpha), interface: interfaceOutcome(json.interface), turn: parseTurn(json) };
}

/** p(g*). */
export function inferredProbability(assistance: ShownAssistance): number {
  return clamp01(assistance.belief[assistance.inferredGoal] ?? 0);
}

/** How far p(g*) is above chance: 0 for a uniform belief, 1 for certainty (and with one goal). */
export function inferenceCertainty(assistance: ShownAssistance): number {
  const n = assistance.belief.length;
  if (n <= 1) return 1;
  const chance = 1 / n;
  return clamp01((inferredProbability(assistance) - chance) / (1 - chance));
}
