/**
 * Chapter 6's turn taking on the participant's screen (docs/shared-control.md; Sec. 6.7.1: "a
 * text display presented the subject with information regarding the state of interaction"):
 * whose turn it is and, before the robot takes over, how long until it does.
 */
import { clamp01 } from "./interpolate";
import { isRecord } from "../lib/records";

/** `countdown`: the participant has been idle and the robot takes over when it runs out. */
export type Turn = "human" | "countdown" | "autonomy";

export interface TurnState {
  turn: Turn;
  /** Seconds until the robot's turn (countdown only). */
  countdownLeft: number | null;
  /** How far the countdown has run, 0..1: 0 in the human's turn, 1 in the robot's. */
  countdownProgress: number;
}

/** "A trial always started and ended with the subject's turn" (Sec. 6.7.3), and a reconnect resumes with it. */
export const HUMAN_TURN: TurnState = { turn: "human", countdownLeft: null, countdownProgress: 0 };

const TURNS: ReadonlySet<string> = new Set<Turn>(["human", "countdown", "autonomy"]);

function isTurn(value: unknown): value is Turn {
  return typeof value === "string" && TURNS.has(value);
}

function finiteOrNull(value: unknown): number | null {
  return typeof value === "number" && Number.isFinite(value) ? value : null;
}

/** Whether a welcome's `assistance` is the turn-taking back end. */
export function takesTurns(config: unknown): boolean {
  return isRecord(config) && config.kind === "turn-taking";
}

/** A snapshot's turn (`turn`, `countdown_left`, `countdown_progress`), or null if it has none. */
export function parseTurn(assistance: Record<string, unknown>): TurnState | null {
  const { turn, countdown_left: left, countdown_progress: progress } = assistance;
  if (!isTurn(turn)) return null;
  if (turn === "human") return HUMAN_TURN;
  if (turn === "autonomy") return { turn, countdownLeft: null, countdownProgress: 1 };
  const countdownLeft = finiteOrNull(left);
  return {
    turn,
    countdownLeft: countdownLeft === null ? null : Math.max(0, countdownLeft),
    countdownProgress: clamp01(finiteOrNull(progress) ?? 0),
  };
}

/** Whole seconds left of the countdown, rounded up as countdowns are (never 0 while it runs); null outside it. */
export function countdownSeconds(state: TurnState): number | null {
  if (state.turn !== "countdown" || state.countdownLeft === null) return null;
  return Math.max(1, Math.ceil(state.countdownLeft - 1e-9));
}

/** The panel's line: "Your turn", "Robot's turn in 2 s", "Robot's turn". */
export function turnText(state: TurnState): string {
  if (state.turn === "human") return "Your turn";
  if (state.turn === "autonomy") return "Robot's turn";
  const seconds = countdownSeconds(state);
  return seconds === null ? "Robot's turn soon" : `Robot's turn in ${seconds}\u00a0s`;
}
