/**
 * Between the websocket and the assistance panel: every snapshot's assistance goes in
 * (`push`, cheap); what the panel shows comes out at most once per animation frame, from
 * the newest frame, and only when something visible changed. So the panel re-renders at
 * most at the display's rate, and the rest of the live trial not at all.
 */
import { inferredProbability, type ShownAssistance } from "./assistance";
import { goalName, interventionNote, percent } from "./assistanceText";
import { Flash, FLASH_MS } from "./flash";
import type { Control } from "./protocol";
import { HUMAN_TURN, turnText, type Turn, type TurnState } from "./turn";
import { turnColour } from "./turnLook";

/** The panel's turn line: whose turn, in words, and the boundary's colour. */
export interface TurnDisplay {
  turn: Turn;
  text: string;
  colour: string;
}

/** What the assistance panel shows. */
export interface AssistanceDisplay {
  /** alpha, as a whole percentage. */
  alphaPercent: number;
  /** g* (0-based), its name and p(g*) as a whole percentage; null before the first frame. */
  goal: { index: number; name: string; percent: number } | null;
  /** The interface layer's latest correction or block, while it is flashed. */
  note: string | null;
  /** The trial has chapter 4's interface layer (whose notes get a line of their own). */
  hasInterface: boolean;
  /** The arbitration blends (alpha can be above 0); false for `"type": "none"`. */
  blends: boolean;
  /** Chapter 6's turn; null without turn taking. */
  turn: TurnDisplay | null;
}

/** What a trial's welcome says that the display needs. */
export interface AssistanceContext {
  goalNames: readonly (string | null)[];
  keys: Control["keys"];
  hasInterface: boolean;
  blends: boolean;
  /** The back end takes turns with the participant (chapter 6). */
  takesTurns: boolean;
}

export interface FrameScheduler {
  request(callback: () => void): number;
  cancel(handle: number): void;
}

const animationFrames: FrameScheduler = {
  request: (callback) => requestAnimationFrame(callback),
  cancel: (handle) => cancelAnimationFrame(handle),
};

const NO_CONTEXT: AssistanceContext = { goalNames: [], keys: {}, hasInterface: false, blends: true, takesTurns: false };

/** Whose turn it is: the frame's, and before the first frame of a turn-taking trial the participant's. */
export function currentTurn(frame: ShownAssistance | null, context: AssistanceContext): TurnState | null {
  return frame?.turn ?? (context.takesTurns ? HUMAN_TURN : null);
}

function turnDisplay(state: TurnState | null): TurnDisplay | null {
  return state ? { turn: state.turn, text: turnText(state), colour: turnColour(state) } : null;
}

function sameTurn(a: TurnDisplay | null, b: TurnDisplay | null): boolean {
  return a === b || (a !== null && b !== null && a.turn === b.turn && a.text === b.text && a.colour === b.colour);
}

export function assistanceDisplay(frame: ShownAssistance | null, context: AssistanceContext, note: string | null): AssistanceDisplay {
  return {
    alphaPercent: frame ? percent(frame.alpha) : 0,
    goal: frame
      ? { index: frame.inferredGoal, name: goalName(context.goalNames, frame.inferredGoal), percent: percent(inferredProbability(frame)) }
      : null,
    note,
    hasInterface: context.hasInterface,
    blends: context.blends,
    turn: turnDisplay(currentTurn(frame, context)),
  };
}

export function sameDisplay(a: AssistanceDisplay, b: AssistanceDisplay): boolean {
  return (
    a.alphaPercent === b.alphaPercent &&
    a.note === b.note &&
    a.hasInterface === b.hasInterface &&
    a.blends === b.blends &&
    sameTurn(a.turn, b.turn) &&
    (a.goal === b.goal ||
      (a.goal !== null &&
        b.goal !== null &&
        a.goal.index === b.goal.index &&
        a.goal.name === b.goal.name &&
        a.goal.percent === b.goal.percent))
  );
}

export class AssistanceFeed {
  private frame: ShownAssistance | null = null;
  private context: AssistanceContext = NO_CONTEXT;
  private display: AssistanceDisplay = assistanceDisplay(null, NO_CONTEXT, null);
  private readonly listeners = new Set<() => void>();
  private pending: number | null = null;
  private readonly flash: Flash;

  constructor(
    private readonly frames: FrameScheduler = animationFrames,
    flashMs = FLASH_MS,
  ) {
    this.flash = new Flash(() => this.schedule(), flashMs);
  }

  /** A new connection: nothing shown until its first frame. */
  start(context: AssistanceContext): void {
    this.context = context;
    this.frame = null;
    this.flash.clear();
    this.schedule();
  }

  push(frame: ShownAssistance): void {
    this.frame = frame;
    const note = interventionNote(frame.interface, this.context.keys);
    if (note) this.flash.show(note);
    this.schedule();
  }

  /** The newest frame's assistance (what the world is drawn with). */
  latest(): ShownAssistance | null {
    return this.frame;
  }

  /** Whose turn it is now (what the boundary is drawn with); null without turn taking. */
  turn(): TurnState | null {
    return currentTurn(this.frame, this.context);
  }

  /** For `useSyncExternalStore`. */
  readonly subscribe = (listener: () => void): (() => void) => {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  };

  /** For `useSyncExternalStore`: the same object until something visible changes. */
  readonly current = (): AssistanceDisplay => this.display;

  /** Stops pending work (the trial's page goes); the feed can start again. */
  stop(): void {
    this.flash.clear();
    if (this.pending !== null) this.frames.cancel(this.pending);
    this.pending = null;
  }

  private schedule(): void {
    if (this.pending !== null) return;
    this.pending = this.frames.request(() => {
      this.pending = null;
      this.publish();
    });
  }

  private publish(): void {
    const next = assistanceDisplay(this.frame, this.context, this.flash.text);
    if (sameDisplay(next, this.display)) return;
    this.display = next;
    for (const listener of this.listeners) listener();
  }
}
