/**
 * The stages of an `interface-calibration` trial (Sec. 4.4.2), as a pure state machine:
 *
 *     intro -> attempt 0 -> ... -> attempt k -> done
 *     attempt = [mapping] -> [training] -> test 0 -> refresher -> test 1 -> ... -> check
 *
 * - `mapping` (internal model with training only): the true mapping f, continued when ready;
 * - `training`: the attempt's practice prompts, each followed by feedback;
 * - `test` s: segment s of the test: one block when a refresher comes between the blocks,
 *   else every block in one go; `refresher` s: the page before segment s (s >= 1);
 * - the check after the last segment: below the criterion with attempts left `retry` (a page
 *   that says so; continuing starts the next attempt, with its own random orders), else `done`.
 *
 * Every transition counts up `step`; the events of a stage name the step they belong to, so a
 * late or doubled event (two clicks, a key and a breath in the same frame) changes nothing.
 * The random orders are drawn before the machine runs (`planAttempt`), so it stays pure.
 */
import { promptOrder, shuffled, type PromptedTrial } from "./promptRun";
import { accuracy, type Scoring } from "./scoring";

/** The prompts of one attempt, in the order shown. */
export interface AttemptPlan {
  training: readonly string[];
  /** The test's segments: one per block with a refresher between blocks, else one in all. */
  segments: readonly (readonly string[])[];
}

/** What the machine needs of the spec. */
export interface FlowConfig extends Scoring {
  /** The accuracy an attempt must reach; null: one attempt, whatever it scores. */
  criterion: number | null;
  maxAttempts: number;
}

/** A practice trial, with the index of the attempt it preceded. */
export type TrainingTrial = PromptedTrial & { attempt: number };

/** A finished attempt's test trials and their accuracy. */
export interface AttemptResult {
  trials: readonly PromptedTrial[];
  accuracy: number;
}

export type Stage =
  | { kind: "intro" }
  | { kind: "mapping" }
  | { kind: "training" }
  | { kind: "test"; segment: number }
  | { kind: "refresher"; segment: number }
  | { kind: "retry" }
  | { kind: "done" };

export interface FlowState {
  config: FlowConfig;
  /** One plan per possible attempt (empty before `start`). */
  plans: readonly AttemptPlan[];
  stage: Stage;
  step: number;
  /** The attempt under way (or the last one, when done). */
  attempt: number;
  /** The finished attempts, in order. */
  attempts: readonly AttemptResult[];
  training: readonly TrainingTrial[];
  /** The test trials of the attempt under way so far. */
  current: readonly PromptedTrial[];
}

export type FlowAction =
  /** Start pressed: `plans` holds at least one plan (one per attempt that may be made). */
  | { type: "start"; plans: readonly AttemptPlan[] }
  /** Continue from the mapping, a refresher or the retry page. */
  | { type: "continue"; step: number }
  /** The training run or a test segment finished with `trials`. */
  | { type: "finished"; step: number; trials: readonly PromptedTrial[] };

/** The attempt's orders: `training` prompts drawn in shuffled passes over `prompts`, then the blocks. */
export function planAttempt(
  prompts: readonly string[],
  options: { blocks: number; training: number; refresher: boolean },
  random: () => number = Math.random,
): AttemptPlan {
  const training: string[] = [];
  while (prompts.length > 0 && training.length < options.training) training.push(...shuffled(prompts, random));
  const blocks = Array.from({ length: options.blocks }, () => promptOrder(prompts, 1, random));
  return { training: training.slice(0, options.training), segments: options.refresher ? blocks : [blocks.flat()] };
}

export function startFlow(config: FlowConfig): FlowState {
  return { config, plans: [], stage: { kind: "intro" }, step: 0, attempt: 0, attempts: [], training: [], current: [] };
}

/** The plan of the attempt under way. */
export function currentPlan(state: FlowState): AttemptPlan {
  return state.plans[state.attempt] ?? { training: [], segments: [[]] };
}

/** Test prompts of the attempt under way before segment `segment`, and in all. */
export function testProgress(state: FlowState, segment: number): { offset: number; total: number } {
  const segments = currentPlan(state).segments;
  const sizes = segments.map((s) => s.length);
  return { offset: sizes.slice(0, segment).reduce((a, b) => a + b, 0), total: sizes.reduce((a, b) => a + b, 0) };
}

function to(state: FlowState, stage: Stage, change: Partial<FlowState> = {}): FlowState {
  return { ...state, ...change, stage, step: state.step + 1 };
}

function beginAttempt(state: FlowState, attempt: number): FlowState {
  const plan = state.plans[attempt] ?? { training: [], segments: [[]] };
  const stage: Stage =
    plan.training.length === 0
      ? { kind: "test", segment: 0 }
      : state.config.protocol === "internal-model"
        ? { kind: "mapping" }
        : { kind: "training" };
  return to(state, stage, { attempt, current: [] });
}

function endAttempt(state: FlowState, trials: readonly PromptedTrial[]): FlowState {
  const result: AttemptResult = { trials, accuracy: accuracy(state.config, trials) };
  const attempts = [...state.attempts, result];
  const { criterion, maxAttempts } = state.config;
  const passed = criterion === null || result.accuracy >= criterion;
  const stage: Stage = passed || attempts.length >= maxAttempts ? { kind: "done" } : { kind: "retry" };
  return to(state, stage, { attempts, current: trials });
}

export function flowReducer(state: FlowState, action: FlowAction): FlowState {
  const { stage } = state;
  switch (action.type) {
    case "start":
      if (stage.kind !== "intro" || action.plans.length === 0) return state;
      return beginAttempt({ ...state, plans: action.plans }, 0);
    case "continue":
      if (action.step !== state.step) return state;
      if (stage.kind === "mapping") return to(state, { kind: "training" });
      if (stage.kind === "refresher") return to(state, { kind: "test", segment: stage.segment });
      if (stage.kind === "retry") return beginAttempt(state, state.attempt + 1);
      return state;
    case "finished": {
      if (action.step !== state.step) return state;
      if (stage.kind === "training") {
        const practised = action.trials.map((t) => ({ ...t, attempt: state.attempt }));
        return to(state, { kind: "test", segment: 0 }, { training: [...state.training, ...practised] });
      }
      if (stage.kind !== "test") return state;
      const current = [...state.current, ...action.trials];
      const next = stage.segment + 1;
      if (next < currentPlan(state).segments.length) return to(state, { kind: "refresher", segment: next }, { current });
      return endAttempt(state, current);
    }
  }
}

/** A trial as posted: `samples` only when there are some. */
export interface TrialJson {
  [key: string]: string | number | null | number[];
  prompt: string;
  response: string | null;
  rt_ms: number | null;
}

function trialJson(trial: PromptedTrial): TrialJson {
  const out: TrialJson = { prompt: trial.prompt, response: trial.response, rt_ms: trial.rt_ms };
  if (trial.samples !== undefined) out.samples = [...trial.samples];
  return out;
}

/** The response posted when done (`calibration.py`'s module docstring). */
export interface CalibrationResponse {
  [key: string]: TrialJson[] | { trials: TrialJson[]; accuracy: number }[] | (TrialJson & { attempt: number })[];
  trials: TrialJson[];
  attempts: { trials: TrialJson[]; accuracy: number }[];
  training: (TrialJson & { attempt: number })[];
}

/** The response of a finished flow: the final attempt's trials, every attempt, the practice trials. */
export function responseOf(state: FlowState): CalibrationResponse {
  const attempts = state.attempts.map((a) => ({ trials: a.trials.map(trialJson), accuracy: a.accuracy }));
  return {
    trials: attempts.at(-1)?.trials.map((t) => ({ ...t })) ?? [],
    attempts,
    training: state.training.map((t) => ({ ...trialJson(t), attempt: t.attempt })),
  };
}
