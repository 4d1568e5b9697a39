import { describe, expect, it } from "vitest";
import {
  flowReducer,
  planAttempt,
  responseOf,
  startFlow,
  testProgress,
  type AttemptPlan,
  type FlowConfig,
  type FlowState,
} from "./calibrationFlow";
import { feedbackOf } from "./feedback";
import type { PromptedTrial } from "./promptRun";
import { accuracy, correctAnswer, isCorrect } from "./scoring";

const TRUTH = { move_pos: "soft_puff", move_neg: "soft_sip" };
const INTERNAL: FlowConfig = { protocol: "internal-model", truth: TRUTH, criterion: 0.75, maxAttempts: 3 };
const DISTORTION: FlowConfig = { protocol: "input-distortion", truth: TRUTH, criterion: null, maxAttempts: 1 };

/** A plan with one practice prompt and two test blocks of both prompts. */
const PLAN: AttemptPlan = {
  training: ["move_pos"],
  segments: [
    ["move_pos", "move_neg"],
    ["move_neg", "move_pos"],
  ],
};

const t = (prompt: string, response: string | null, rt: number | null = response === null ? null : 100): PromptedTrial => ({
  prompt,
  response,
  rt_ms: rt,
});
const right = (prompt: string) => t(prompt, TRUTH[prompt as keyof typeof TRUTH]);
const wrong = (prompt: string) => t(prompt, "hard_puff");

function go(state: FlowState, ...actions: ((s: FlowState) => Parameters<typeof flowReducer>[1])[]): FlowState {
  return actions.reduce((s, make) => flowReducer(s, make(s)), state);
}
const cont = (s: FlowState) => ({ type: "continue" as const, step: s.step });
const done = (trials: PromptedTrial[]) => (s: FlowState) => ({ type: "finished" as const, step: s.step, trials });

describe("planAttempt", () => {
  /** Always the first index: Fisher–Yates with j = 0. */
  const zero = () => 0;

  it("draws the practice prompts in shuffled passes and cuts the last pass", () => {
    const plan = planAttempt(["a", "b", "c"], { blocks: 2, training: 5, refresher: true }, zero);
    expect(plan.training).toHaveLength(5);
    expect([...plan.training.slice(0, 3)].sort()).toEqual(["a", "b", "c"]);
    expect(plan.segments).toHaveLength(2);
    for (const block of plan.segments) expect([...block].sort()).toEqual(["a", "b", "c"]);
  });

  it("runs every block in one segment without a refresher, and no training with 0", () => {
    const plan = planAttempt(["a", "b"], { blocks: 3, training: 0, refresher: false }, zero);
    expect(plan.training).toEqual([]);
    expect(plan.segments).toHaveLength(1);
    expect(plan.segments[0]).toHaveLength(6);
  });
});

describe("the flow", () => {
  it("runs mapping, training, a block, the refresher, a block; repeats below the criterion; then passes", () => {
    let s = startFlow(INTERNAL);
    expect(s.stage).toEqual({ kind: "intro" });
    expect(flowReducer(s, cont(s))).toBe(s); // nothing to continue yet
    s = flowReducer(s, { type: "start", plans: [PLAN, PLAN, PLAN] });
    expect(s.stage).toEqual({ kind: "mapping" });
    s = go(s, cont);
    expect(s.stage).toEqual({ kind: "training" });
    s = go(s, done([wrong("move_pos")]));
    expect(s.stage).toEqual({ kind: "test", segment: 0 });
    expect(testProgress(s, 0)).toEqual({ offset: 0, total: 4 });
    s = go(s, done([right("move_pos"), wrong("move_neg")]));
    expect(s.stage).toEqual({ kind: "refresher", segment: 1 });
    expect(testProgress(s, 1)).toEqual({ offset: 2, total: 4 });
    s = go(s, cont);
    expect(s.stage).toEqual({ kind: "test", segment: 1 });
    s = go(s, done([right("move_neg"), t("move_pos", null)]));
    // 2 of 4 = 0.5 < 0.75, with attempts left.
    expect(s.stage).toEqual({ kind: "retry" });
    expect(s.attempts.map((a) => a.accuracy)).toEqual([0.5]);

    s = go(s, cont);
    expect(s).toMatchObject({ attempt: 1, stage: { kind: "mapping" }, current: [] });
    s = go(
      s,
      cont,
      done([right("move_pos")]),
      done([right("move_pos"), right("move_neg")]),
      cont,
      done([right("move_neg"), wrong("move_pos")]),
    );
    expect(s.stage).toEqual({ kind: "done" }); // 3 of 4 = 0.75 reaches it

    expect(responseOf(s)).toEqual({
      trials: [right("move_pos"), right("move_neg"), right("move_neg"), wrong("move_pos")],
      attempts: [
        { trials: [right("move_pos"), wrong("move_neg"), right("move_neg"), t("move_pos", null)], accuracy: 0.5 },
        { trials: [right("move_pos"), right("move_neg"), right("move_neg"), wrong("move_pos")], accuracy: 0.75 },
      ],
      training: [
        { ...wrong("move_pos"), attempt: 0 },
        { ...right("move_pos"), attempt: 1 },
      ],
    });
  });

  it("ends below the criterion when no attempts are left", () => {
    const plan: AttemptPlan = { training: [], segments: [["move_pos"]] };
    let s = flowReducer(startFlow({ ...INTERNAL, maxAttempts: 2 }), { type: "start", plans: [plan, plan] });
    expect(s.stage).toEqual({ kind: "test", segment: 0 }); // no training: no mapping either
    s = go(s, done([wrong("move_pos")]));
    expect(s.stage).toEqual({ kind: "retry" });
    s = go(s, cont, done([wrong("move_pos")]));
    expect(s.stage).toEqual({ kind: "done" });
    expect(responseOf(s).attempts.map((a) => a.accuracy)).toEqual([0, 0]);
    expect(responseOf(s).training).toEqual([]);
  });

  it("makes one attempt without a criterion, and trains the input distortion without a mapping", () => {
    const plan: AttemptPlan = { training: ["soft_puff"], segments: [["soft_puff", "hard_puff"]] };
    let s = flowReducer(startFlow(DISTORTION), { type: "start", plans: [plan] });
    expect(s.stage).toEqual({ kind: "training" });
    s = go(s, done([t("soft_puff", "hard_puff")]), done([t("soft_puff", "soft_sip"), t("hard_puff", null)]));
    expect(s.stage).toEqual({ kind: "done" });
    expect(responseOf(s).attempts).toEqual([{ trials: [t("soft_puff", "soft_sip"), t("hard_puff", null)], accuracy: 0 }]);
  });

  it("ignores stale and doubled events", () => {
    let s = flowReducer(startFlow(INTERNAL), { type: "start", plans: [PLAN, PLAN, PLAN] });
    const mappingStep = s.step;
    s = go(s, cont);
    // A second continue from the mapping page (a click and a breath at once) does nothing.
    expect(flowReducer(s, { type: "continue", step: mappingStep })).toBe(s);
    // A training run may not finish twice, nor a test segment for the training step.
    const trained = go(s, done([right("move_pos")]));
    expect(flowReducer(trained, { type: "finished", step: s.step, trials: [] })).toBe(trained);
    expect(flowReducer(trained, cont(trained))).toBe(trained); // no continue in a test
    expect(flowReducer(trained, { type: "start", plans: [PLAN] })).toBe(trained);
    expect(flowReducer(startFlow(INTERNAL), { type: "start", plans: [] }).stage).toEqual({ kind: "intro" });
  });

  it("posts samples only where a trial has them", () => {
    const plan: AttemptPlan = { training: ["soft_puff"], segments: [["soft_puff"]] };
    let s = flowReducer(startFlow(DISTORTION), { type: "start", plans: [plan] });
    s = go(s, done([{ ...t("soft_puff", "soft_puff"), samples: [0.1, 0.2] }]), done([t("soft_puff", "soft_puff")]));
    const response = responseOf(s);
    expect(response.training).toEqual([{ prompt: "soft_puff", response: "soft_puff", rt_ms: 100, samples: [0.1, 0.2], attempt: 0 }]);
    expect(Object.keys(response.trials[0] ?? {})).toEqual(["prompt", "response", "rt_ms"]);
  });
});

describe("scoring and feedback", () => {
  const labels = { soft_puff: "soft puff", soft_sip: "soft sip", hard_puff: "hard puff", move_pos: "move forward" };

  it("scores as the server: f(a) for the internal model, the prompt itself for the distortion, a timeout wrong", () => {
    expect(correctAnswer(INTERNAL, "move_pos")).toBe("soft_puff");
    expect(correctAnswer(INTERNAL, "unknown")).toBeNull();
    expect(correctAnswer(DISTORTION, "hard_puff")).toBe("hard_puff");
    expect(isCorrect(INTERNAL, t("unknown", null))).toBe(false);
    expect(accuracy(DISTORTION, [t("soft_puff", "soft_puff"), t("soft_sip", "soft_puff"), t("hard_puff", null)])).toBeCloseTo(1 / 3, 12);
    expect(accuracy(INTERNAL, [])).toBe(0);
  });

  it("says right or not, and which input does the task", () => {
    expect(feedbackOf(INTERNAL, labels, t("move_pos", "soft_puff"))).toEqual({
      correct: true,
      text: "Right: soft puff is how to move forward.",
    });
    expect(feedbackOf(INTERNAL, labels, t("move_pos", "soft_sip"))).toEqual({
      correct: false,
      text: "Not quite: to move forward, use soft puff (not soft sip).",
    });
    expect(feedbackOf(INTERNAL, labels, t("move_pos", null)).text).toBe("Time is up. To move forward, use soft puff.");
  });

  it("says what was measured", () => {
    expect(feedbackOf(DISTORTION, labels, t("soft_puff", "hard_puff"))).toEqual({
      correct: false,
      text: "We measured: hard puff. You were asked for soft puff.",
    });
    expect(feedbackOf(DISTORTION, labels, t("soft_puff", "soft_puff"))).toEqual({ correct: true, text: "We measured: soft puff. Right!" });
    expect(feedbackOf(DISTORTION, labels, t("soft_sip", null)).text).toBe("Nothing measured in time. You were asked for soft sip.");
  });
});
