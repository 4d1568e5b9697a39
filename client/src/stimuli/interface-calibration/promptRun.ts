/** The prompted trials of an `interface-calibration` run (Sec. 4.4.2), as a pure state machine. */

/** One prompted trial as the response records it; `response` and `rt_ms` are null on a timeout. */
export type PromptedTrial = { prompt: string; response: string | null; rt_ms: number | null };

/** A uniformly random permutation (Fisher–Yates). */
export function shuffled<T>(items: readonly T[], random: () => number = Math.random): T[] {
  const out = [...items];
  for (let i = out.length - 1; i > 0; i -= 1) {
    const j = Math.floor(random() * (i + 1));
    [out[i], out[j]] = [out[j] as T, out[i] as T];
  }
  return out;
}

/** `blocks` blocks, each every prompt once in its own random order. */
export function promptOrder(prompts: readonly string[], blocks: number, random: () => number = Math.random): string[] {
  return Array.from({ length: blocks }, () => shuffled(prompts, random)).flat();
}

/** `prompt`: a prompt is shown; `blank`: the short pause after it; `finished`: every prompt answered or timed out. */
export type RunPhase = "prompt" | "blank" | "finished";

export interface RunState {
  order: readonly string[];
  /** The prompt shown (or last shown, in the blank). */
  index: number;
  phase: RunPhase;
  trials: readonly PromptedTrial[];
}

export type RunAction =
  /** The prompt `index` was answered (`response` null: it ran out). */
  | { type: "answer"; index: number; response: string | null; rtMs: number | null }
  /** The blank is over: the next prompt. */
  | { type: "next" };

export function startRun(order: readonly string[]): RunState {
  return { order, index: 0, phase: order.length > 0 ? "prompt" : "finished", trials: [] };
}

export function runReducer(state: RunState, action: RunAction): RunState {
  switch (action.type) {
    case "answer": {
      // A late key press or timer of a prompt already answered changes nothing.
      if (state.phase !== "prompt" || action.index !== state.index) return state;
      const prompt = state.order[state.index] ?? "";
      const trials = [...state.trials, { prompt, response: action.response, rt_ms: action.rtMs }];
      const last = state.index + 1 >= state.order.length;
      return { ...state, trials, phase: last ? "finished" : "blank" };
    }
    case "next":
      if (state.phase !== "blank") return state;
      return { ...state, index: state.index + 1, phase: "prompt" };
  }
}
