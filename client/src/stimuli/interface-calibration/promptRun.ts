/**
 * The prompted trials of one run of an `interface-calibration` trial (Sec. 4.4.2) — a
 * training run or one segment of the test — as a pure state machine.
 *
 * A prompt is shown until it is answered or runs out; then comes a pause: in the test a short
 * blank (no feedback), in training the feedback on the answer. After the last prompt the run
 * is finished (in training after that prompt's feedback).
 */

/**
 * One prompted trial as the response records it; `response` and `rt_ms` are null on a
 * timeout. `samples`: the device's raw values while the prompt was shown (gamepad pressure
 * only, for the log).
 */
export type PromptedTrial = { prompt: string; response: string | null; rt_ms: number | null; samples?: number[] };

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

/**
 * `prompt`: a prompt is shown; `blank`: the short pause after a test prompt; `feedback`: the
 * feedback after a training prompt; `finished`: every prompt answered or timed out.
 */
export type RunPhase = "prompt" | "blank" | "feedback" | "finished";

export interface RunState {
  order: readonly string[];
  /** Training: each answer is followed by its feedback (also the last one's). */
  feedback: boolean;
  /** The prompt shown (or last shown, in the pause). */
  index: number;
  phase: RunPhase;
  trials: readonly PromptedTrial[];
}

export type RunAction =
  /** The prompt `index` was answered (`response` null: it ran out). */
  | { type: "answer"; index: number; response: string | null; rtMs: number | null; samples?: number[] }
  /** The pause is over: the next prompt (or the end, after the last feedback). */
  | { type: "next" };

/** What a run is started with. */
export interface RunInit {
  order: readonly string[];
  /** Whether answers get feedback (training). */
  feedback?: boolean;
}

export function startRun(init: RunInit | readonly string[]): RunState {
  const { order, feedback = false } = isOrder(init) ? { order: init } : init;
  return { order, feedback, index: 0, phase: order.length > 0 ? "prompt" : "finished", trials: [] };
}

function isOrder(init: RunInit | readonly string[]): init is readonly string[] {
  return Array.isArray(init);
}

export function runReducer(state: RunState, action: RunAction): RunState {
  const last = state.index + 1 >= state.order.length;
  switch (action.type) {
    case "answer": {
      // A late key press or timer of a prompt already answered changes nothing.
      if (state.phase !== "prompt" || action.index !== state.index) return state;
      const prompt = state.order[state.index] ?? "";
      const trial: PromptedTrial = { prompt, response: action.response, rt_ms: action.rtMs };
      if (action.samples !== undefined) trial.samples = action.samples;
      const phase: RunPhase = state.feedback ? "feedback" : last ? "finished" : "blank";
      return { ...state, trials: [...state.trials, trial], phase };
    }
    case "next":
      if (state.phase === "feedback" && last) return { ...state, phase: "finished" };
      if (state.phase !== "blank" && state.phase !== "feedback") return state;
      return { ...state, index: state.index + 1, phase: "prompt" };
  }
}
