// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type { JsonValue } from "../../api/types";
import { fakePads } from "../../input/fakePad";
import { GamepadTracker } from "../../input/gamepad";
import { DEFAULT_THRESHOLDS } from "../../input/pressure";
import { trial } from "../../test/fakeApi";
import { makeSpec, type SpecKeys } from "../../test/specs";
import type { CalibrationResponse } from "./calibrationFlow";
import { CONTINUE_ARM_MS, InterfaceCalibration } from "./InterfaceCalibration";
import type { PromptedTrial } from "./promptRun";
import { BLANK_MS, FEEDBACK_MS } from "./usePromptRun";

/** What the server serves for a sip-and-puff (its labels and keyboard emulation filled in). */
const LABELS = {
  soft_puff: "soft puff",
  soft_sip: "soft sip",
  hard_puff: "hard puff",
  hard_sip: "hard sip",
  move_pos: "move in the positive direction",
  move_neg: "move in the negative direction",
  mode_next: "switch to the next mode",
  mode_prev: "switch to the previous mode",
};
const KEYS = {
  ArrowUp: "soft_puff",
  w: "soft_puff",
  ArrowDown: "soft_sip",
  s: "soft_sip",
  " ": "hard_puff",
  PageUp: "hard_puff",
  n: "hard_sip",
  PageDown: "hard_sip",
};
const CHOICES = ["soft_puff", "soft_sip", "hard_puff", "hard_sip"];
const TASK_PROMPTS = ["move_pos", "move_neg", "mode_next", "mode_prev"];
/** f of a sip-and-puff under bidirectional cyclic switching, as served in `truth`. */
const TRUTH: Record<string, string> = { move_pos: "soft_puff", move_neg: "soft_sip", mode_next: "hard_puff", mode_prev: "hard_sip" };

type Protocol = SpecKeys<"interface-calibration">["protocol"];

/** A served spec: by default without training, refreshers or proficiency (one run of every block). */
function renderCalibration(protocol: Protocol, keys: Partial<SpecKeys<"interface-calibration">> = {}, tracker?: GamepadTracker) {
  const spec = makeSpec("interface-calibration", {
    protocol,
    labels: LABELS,
    keys: KEYS,
    choices: CHOICES,
    prompts: protocol === "internal-model" ? TASK_PROMPTS : CHOICES,
    truth: TRUTH,
    modeSwitching: "bidirectional-cyclic",
    blocks: 2,
    timeLimit: 2,
    trainingPrompts: 0,
    refresher: false,
    instructions: "<p>Practice with your device.</p>",
    ...keys,
  });
  const submit = vi.fn<(response: JsonValue) => void>();
  const view = render(
    <InterfaceCalibration
      trial={trial(0, spec)}
      spec={spec}
      filesBase="/files/demo/"
      submit={submit}
      busy={false}
      rejection={null}
      {...(tracker ? { tracker } : {})}
    />,
  );
  return { submit, view, spec };
}

const advance = (ms: number) => act(() => vi.advanceTimersByTime(ms));
const shownPrompt = () => screen.queryByTestId("calibration-prompt")?.getAttribute("data-prompt") ?? null;
/** Presses `key` on the page; true if its default (scrolling) was left alone. */
const press = (key: string, target: Element = document.body) => fireEvent.keyDown(target, { key });
const response = (submit: ReturnType<typeof renderCalibration>["submit"]): CalibrationResponse => {
  expect(submit).toHaveBeenCalledTimes(1);
  return submit.mock.calls[0]?.[0] as CalibrationResponse;
};
const submitted = (submit: ReturnType<typeof renderCalibration>["submit"]): PromptedTrial[] => response(submit).trials as PromptedTrial[];

function expectPermutationPerBlock(trials: readonly PromptedTrial[], prompts: readonly string[]) {
  for (let b = 0; b * prompts.length < trials.length; b += 1) {
    const block = trials.slice(b * prompts.length, (b + 1) * prompts.length).map((t) => t.prompt);
    expect([...block].sort()).toEqual([...prompts].sort());
  }
}

beforeEach(() => vi.useFakeTimers());
afterEach(() => {
  cleanup();
  vi.useRealTimers();
});

describe("InterfaceCalibration: the intro", () => {
  it("shows the instructions, what to do and the keys of each input, then starts on Start", () => {
    renderCalibration("input-distortion");
    expect(screen.getByTestId("instructions").textContent).toBe("Practice with your device.");
    expect(screen.getByTestId("calibration-intro").textContent).toMatch(/produce it as quickly as you can.*8 prompts, 2 seconds each/);
    const rows = Array.from(screen.getByTestId("calibration-legend").querySelectorAll("tbody tr")).map((r) => r.textContent);
    expect(rows).toEqual(["soft puff↑ or W", "soft sip↓ or S", "hard puffSpace or Page Up", "hard sipN or Page Down"]);
    expect(screen.queryByTestId("calibration-prompt")).toBeNull();
    // Space in the intro is left to the browser (it presses the focused Start button).
    expect(press(" ")).toBe(true);
    vi.advanceTimersByTime(10_000);
    expect(screen.queryByTestId("calibration-prompt")).toBeNull();

    fireEvent.click(screen.getByTestId("calibration-start"));
    expect(screen.queryByTestId("instructions")).toBeNull();
    expect(screen.queryByTestId("calibration-start")).toBeNull();
    expect(CHOICES).toContain(shownPrompt());
    expect(document.activeElement).toBe(screen.getByTestId("calibration-stage"));
  });
});

describe("InterfaceCalibration: internal-model", () => {
  it("answers by click and key, times out to null, and records blocks × prompts trials", () => {
    const { submit } = renderCalibration("internal-model", { continueLabel: "Next" });
    fireEvent.click(screen.getByTestId("calibration-start"));
    const shown: string[] = [];

    // 1: a click after 700 ms.
    shown.push(shownPrompt() ?? "");
    expect(screen.getByTestId("calibration-prompt").textContent).toBe(LABELS[shown[0] as keyof typeof LABELS]);
    expect(screen.getByTestId("calibration-countdown").textContent).toMatch(/^2 s/);
    advance(700);
    expect(screen.getByTestId("calibration-choice-soft_sip").textContent).toBe("soft sip↓S");
    fireEvent.click(screen.getByTestId("calibration-choice-soft_sip"));
    // The blank: no prompt, and the buttons answer nothing.
    expect(shownPrompt()).toBeNull();
    expect(screen.getByTestId("calibration-choice-hard_sip").getAttribute("aria-disabled")).toBe("true");
    fireEvent.click(screen.getByTestId("calibration-choice-hard_sip"));
    press("n");
    advance(BLANK_MS);

    // 2: the key of hard sip.
    shown.push(shownPrompt() ?? "");
    advance(250);
    expect(press("n")).toBe(false);
    advance(BLANK_MS);

    // 3: runs out; the countdown counts down on the way.
    shown.push(shownPrompt() ?? "");
    advance(1100);
    expect(screen.getByTestId("calibration-countdown").textContent).toMatch(/^1 s/);
    advance(900);
    expect(shownPrompt()).toBeNull();
    advance(BLANK_MS);

    // 4: Space, with the focus on the stage, is the key of hard puff.
    shown.push(shownPrompt() ?? "");
    press(" ", screen.getByTestId("calibration-stage"));
    advance(BLANK_MS);

    // Block 2: Enter on a focused answer button presses that button (switch access), not a key.
    for (let i = 0; i < 4; i += 1) {
      shown.push(shownPrompt() ?? "");
      const button = screen.getByTestId("calibration-choice-soft_puff");
      button.focus();
      expect(press("Enter", button)).toBe(true);
      fireEvent.click(button);
      advance(BLANK_MS);
    }

    expect(screen.getByTestId("calibration-done").textContent).toMatch(/All prompts done/);
    const next = screen.getByTestId("continue") as HTMLButtonElement;
    expect(next.textContent).toBe("Next");
    expect(next.disabled).toBe(true); // a late key press does not skip ahead
    advance(CONTINUE_ARM_MS);
    fireEvent.click(next);

    const trials = submitted(submit);
    const right = trials.filter((t) => t.response === TRUTH[t.prompt]).length;
    expect(response(submit).attempts).toEqual([{ trials, accuracy: right / trials.length }]);
    expect(response(submit).training).toEqual([]);
    expect(trials).toHaveLength(2 * TASK_PROMPTS.length);
    expect(trials.map((t) => t.prompt)).toEqual(shown);
    expectPermutationPerBlock(trials, TASK_PROMPTS);
    expect(trials.map((t) => t.response)).toEqual([
      "soft_sip",
      "hard_sip",
      null,
      "hard_puff",
      "soft_puff",
      "soft_puff",
      "soft_puff",
      "soft_puff",
    ]);
    expect(trials.slice(0, 4).map((t) => t.rt_ms)).toEqual([700, 250, null, 0]);
  });

  it("takes the order from Math.random (Fisher–Yates, per block)", () => {
    vi.spyOn(Math, "random").mockReturnValue(0);
    const { submit } = renderCalibration("internal-model", { blocks: 1, timeLimit: 1 });
    fireEvent.click(screen.getByTestId("calibration-start"));
    for (let i = 0; i < 4; i += 1) {
      advance(1000);
      advance(BLANK_MS);
    }
    advance(CONTINUE_ARM_MS);
    fireEvent.click(screen.getByTestId("continue"));
    // j = 0 every time: [a, b, c, d] -> [d, b, c, a] -> [c, b, d, a] -> [b, c, d, a].
    expect(submitted(submit).map((t) => t.prompt)).toEqual(["move_neg", "mode_next", "mode_prev", "move_pos"]);
    expect(submitted(submit).every((t) => t.response === null)).toBe(true);
  });
});

describe("InterfaceCalibration: input-distortion", () => {
  it("measures the first key of the device pressed, without buttons, and keeps keys from scrolling", () => {
    const { submit } = renderCalibration("input-distortion", { blocks: 1 });
    fireEvent.click(screen.getByTestId("calibration-start"));
    expect(screen.queryByTestId("calibration-choice-soft_puff")).toBeNull();
    expect(screen.getByTestId("calibration-prompt").textContent).toBe(LABELS[shownPrompt() as keyof typeof LABELS]);

    // Keys of no action and Tab answer nothing; Tab keeps its default.
    expect(press("q")).toBe(true);
    expect(press("Tab")).toBe(true);
    expect(press("End")).toBe(false);
    advance(400);
    expect(press("W")).toBe(false); // Shift or Caps Lock: still soft puff
    expect(press("ArrowDown")).toBe(false); // the blank: prevented, no answer
    advance(BLANK_MS);

    // A key held from the last prompt (auto-repeat) is not an answer.
    expect(fireEvent.keyDown(document.body, { key: "ArrowUp", repeat: true })).toBe(false);
    advance(100);
    expect(press("PageDown")).toBe(false);
    advance(BLANK_MS);

    advance(2000); // a timeout
    advance(BLANK_MS);
    expect(press("PageUp")).toBe(false);
    expect(press(" ")).toBe(true); // the end: nothing prevented any more

    advance(CONTINUE_ARM_MS);
    fireEvent.click(screen.getByTestId("continue"));
    const trials = submitted(submit);
    expect(trials.map((t) => t.response)).toEqual(["soft_puff", "hard_sip", null, "hard_puff"]);
    expect(trials.map((t) => t.rt_ms)).toEqual([400, 100, null, 0]);
    expectPermutationPerBlock(trials, CHOICES);
  });

  it("leaves no timer behind when it is unmounted in the middle", () => {
    const { view } = renderCalibration("input-distortion");
    fireEvent.click(screen.getByTestId("calibration-start"));
    advance(500);
    expect(vi.getTimerCount()).toBeGreaterThan(0);
    view.unmount();
    expect(vi.getTimerCount()).toBe(0);
    expect(press("ArrowUp")).toBe(true);
  });
});

/** The prompt shown now; fails if there is none. */
const prompt = (): string => {
  const shown = shownPrompt();
  expect(shown).not.toBeNull();
  return shown ?? "";
};
const feedbackText = () => screen.queryByTestId("calibration-feedback")?.textContent ?? null;
const progress = () => screen.getByTestId("calibration-progress").textContent;
/** The answer button of `choice`. */
const choice = (phi: string) => screen.getByTestId(`calibration-choice-${phi}`);
/** A wrong answer to task prompt `a`. */
const wrongFor = (a: string) => CHOICES.find((phi) => phi !== TRUTH[a]) ?? "";

describe("InterfaceCalibration: attempts, training and refreshers (internal model)", () => {
  it("repeats training and test below the criterion, then posts every attempt and the practice trials", () => {
    const { submit } = renderCalibration("internal-model", {
      trainingPrompts: 2,
      refresher: true,
      proficiency: { accuracy: 0.75, maxAttempts: 2 },
    });
    expect(screen.getByTestId("calibration-intro").textContent).toMatch(
      /First you see which input does what, then you practise with 2 prompts.*The test: 8 prompts, 2 seconds each in 2 parts with a short break between them, without feedback\. If fewer than 75% of your test answers are right, you practise and take the test again \(at most 2 times in all\)\./,
    );
    fireEvent.click(screen.getByTestId("calibration-start"));
    const training: (PromptedTrial & { attempt: number })[] = [];
    const tests: PromptedTrial[][] = [[], []];

    /** Answers the prompt shown with `phi` (a click, or its key) after `ms`. */
    const answer = (into: PromptedTrial[], phi: string | null, ms: number, by: "click" | "key" = "click") => {
      const a = prompt();
      advance(ms);
      if (phi === null) {
        advance(2000 - ms); // runs out
        into.push({ prompt: a, response: null, rt_ms: null });
        return;
      }
      if (by === "click") fireEvent.click(choice(phi));
      else expect(press(Object.entries(KEYS).find(([, v]) => v === phi)?.[0] ?? "")).toBe(false);
      into.push({ prompt: a, response: phi, rt_ms: ms });
    };

    for (let attempt = 0; attempt < 2; attempt += 1) {
      // The mapping f first: a table, its button focused, which waits before it continues.
      const mapping = screen.getByTestId("calibration-mapping");
      const rows = Array.from(screen.getByTestId("calibration-truth").querySelectorAll("tbody tr")).map((r) => r.textContent);
      expect(rows).toEqual([
        "move in the positive directionsoft puff↑ or W",
        "move in the negative directionsoft sip↓ or S",
        "switch to the next modehard puffSpace or Page Up",
        "switch to the previous modehard sipN or Page Down",
      ]);
      expect(mapping.getAttribute("aria-labelledby")).toBeTruthy();
      const start = screen.getByTestId("calibration-mapping-continue");
      expect(document.activeElement).toBe(start);
      expect(start.getAttribute("aria-disabled")).toBe("true");
      fireEvent.click(start);
      press("w");
      expect(screen.queryByTestId("calibration-mapping")).not.toBeNull(); // not yet
      advance(CONTINUE_ARM_MS);
      expect(start.getAttribute("aria-disabled")).toBeNull();
      expect(press("w")).toBe(false); // a key of the device continues
      expect(screen.queryByTestId("calibration-mapping")).toBeNull();

      // Training: feedback after each answer (right, then wrong), in the live region.
      expect(progress()).toBe(`Attempt ${attempt + 1} of 2 \u00b7 Practice 1 of 2`);
      expect(document.activeElement).toBe(screen.getByTestId("calibration-stage"));
      const first = prompt();
      answer(training, TRUTH[first] ?? "", 300);
      expect(feedbackText()).toBe(
        `Right: ${LABELS[TRUTH[first] as keyof typeof LABELS]} is how to ${LABELS[first as keyof typeof LABELS]}.`,
      );
      expect(screen.getByTestId("calibration-feedback").closest("[aria-live]")).not.toBeNull();
      expect(screen.getByTestId("calibration-feedback").getAttribute("data-correct")).toBe("true");
      expect(choice("soft_puff").getAttribute("aria-disabled")).toBe("true");
      advance(FEEDBACK_MS);
      expect(progress()).toBe(`Attempt ${attempt + 1} of 2 \u00b7 Practice 2 of 2`);
      const second = prompt();
      answer(training, wrongFor(second), 400, "key");
      expect(feedbackText()).toMatch(/^Not quite: to /);
      expect(screen.getByTestId("calibration-feedback").getAttribute("data-correct")).toBe("false");
      advance(FEEDBACK_MS);
      training.slice(-2).forEach((t) => (t.attempt = attempt));

      // The test, block 1: no feedback after an answer, only the blank.
      const into = tests[attempt] ?? [];
      for (let i = 0; i < 4; i += 1) {
        expect(progress()).toBe(`Attempt ${attempt + 1} of 2 \u00b7 Prompt ${i + 1} of 8`);
        const a = prompt();
        answer(into, attempt === 0 ? wrongFor(a) : (TRUTH[a] ?? ""), 100 + i);
        expect(feedbackText()).toBeNull();
        expect(shownPrompt()).toBeNull();
        if (i < 3) advance(BLANK_MS);
      }

      // The refresher: the mapping again; no prompt until the participant continues.
      expect(screen.getByTestId("calibration-refresher").textContent).toMatch(/Part 1 of 2 done/);
      expect(screen.getByTestId("calibration-refresher").querySelector("[data-testid=calibration-truth]")).not.toBeNull();
      advance(5000);
      expect(shownPrompt()).toBeNull();
      const onward = screen.getByTestId("calibration-refresher-continue");
      expect(document.activeElement).toBe(onward);
      expect(press("Enter", onward)).toBe(true); // the browser presses the focused button
      fireEvent.click(onward);

      // Block 2: attempt 1 gets two right and two timeouts (2 of 8 in all), attempt 2 one wrong (7 of 8).
      for (let i = 0; i < 4; i += 1) {
        expect(progress()).toBe(`Attempt ${attempt + 1} of 2 \u00b7 Prompt ${i + 5} of 8`);
        const a = prompt();
        const phi = attempt === 0 ? (i < 2 ? (TRUTH[a] ?? "") : null) : i === 3 ? wrongFor(a) : (TRUTH[a] ?? "");
        answer(into, phi, 200);
        if (i < 3) advance(BLANK_MS);
      }

      if (attempt === 0) {
        expect(screen.getByTestId("calibration-retry-score").textContent).toBe(
          "You answered 2 of 8 test prompts right (25%); 75% are needed. You will practise and take the test again (attempt 2 of 2).",
        );
        const again = screen.getByTestId("calibration-retry-continue");
        expect(document.activeElement).toBe(again);
        advance(CONTINUE_ARM_MS);
        fireEvent.click(again);
      }
    }

    expect(screen.getByTestId("calibration-done").textContent).toMatch(/All prompts done/);
    advance(CONTINUE_ARM_MS);
    fireEvent.click(screen.getByTestId("continue"));
    const [first, second] = tests;
    expect(response(submit)).toEqual({
      trials: second,
      attempts: [
        { trials: first, accuracy: 0.25 },
        { trials: second, accuracy: 0.875 },
      ],
      training,
    });
    expect(training.map((t) => t.attempt)).toEqual([0, 0, 1, 1]);
    for (const trials of tests) {
      expect(trials).toHaveLength(8);
      expectPermutationPerBlock(trials ?? [], TASK_PROMPTS);
    }
  });
});

/** A sip-and-puff on a gamepad axis, as served (thresholds and keyboard stand-ins filled in). */
const PRESSURE_INPUT = {
  device: "gamepad-pressure" as const,
  axis: 0,
  invert: false,
  thresholds: DEFAULT_THRESHOLDS,
  keys: KEYS,
  useDeviceCheck: true,
  showSignal: false,
};

describe("InterfaceCalibration: a pressure device (input distortion)", () => {
  it("reads whole breaths from the pad, shows the signal in training only, and keeps the samples", () => {
    const pads = fakePads();
    const tracker = new GamepadTracker(pads.source);
    const { submit, view } = renderCalibration("input-distortion", { input: PRESSURE_INPUT, trainingPrompts: 1, refresher: true }, tracker);
    const breath = (p: number) => pads.update(0, { axes: [p, 0, 0, 0] });
    const status = () => screen.getByTestId("calibration-device-status");

    // The intro: the device's breaths beside the keys; the pad is woken by a hard breath.
    const rows = Array.from(screen.getByTestId("calibration-legend").querySelectorAll("tbody tr")).map((r) => r.textContent);
    expect(rows).toEqual([
      "soft puffblow gently↑ or W",
      "soft sipsuck gently↓ or S",
      "hard puffblow hardSpace or Page Up",
      "hard sipsuck hardN or Page Down",
    ]);
    expect(status().getAttribute("data-state")).toBe("waiting");
    pads.connect({ axes: [0.9, 0, 0, 0] });
    advance(50);
    expect(status().textContent).toBe("Your device is connected.");
    breath(0);
    advance(50);
    fireEvent.click(screen.getByTestId("calibration-start"));

    // Training: the live signal, then what was measured. A hard breath passes the soft band first.
    const practised = prompt();
    expect(screen.getByTestId("device-signal").getAttribute("data-state")).toBe("connected");
    breath(0.2);
    advance(100);
    expect(screen.getByTestId("device-signal").getAttribute("data-classified")).toBe("soft_puff");
    breath(0.7);
    advance(40);
    expect(shownPrompt()).toBeNull();
    expect(feedbackText()).toBe(
      practised === "hard_puff"
        ? "We measured: hard puff. Right!"
        : `We measured: hard puff. You were asked for ${LABELS[practised as keyof typeof LABELS]}.`,
    );
    expect(screen.getByTestId("device-signal").getAttribute("data-classified")).toBe("hard_puff");
    breath(0);
    advance(FEEDBACK_MS);

    // The test: no signal, no feedback. 1: a hard breath answers hard puff, not soft puff.
    expect(screen.queryByTestId("device-signal")).toBeNull();
    const shown = [prompt()];
    breath(0.3);
    advance(160);
    breath(0.5);
    advance(48);
    expect(shownPrompt()).not.toBeNull(); // soft so far: nothing yet
    breath(0.8);
    advance(32);
    expect(shownPrompt()).toBeNull();
    expect(feedbackText()).toBeNull();
    breath(0);
    advance(BLANK_MS);

    // 2: a soft sip, answered when the breath ends.
    shown.push(prompt());
    breath(-0.25);
    advance(300);
    expect(shownPrompt()).not.toBeNull();
    breath(0);
    advance(32);
    expect(shownPrompt()).toBeNull();

    // 3: a breath begun in the blank answers nothing, even ending as a soft puff in the prompt; a key still answers.
    breath(0.25);
    advance(BLANK_MS);
    shown.push(prompt());
    advance(200);
    breath(0);
    advance(100);
    expect(shownPrompt()).toBe(shown[2]);
    expect(press("n")).toBe(false);
    expect(shownPrompt()).toBeNull();
    advance(BLANK_MS);

    // 4: runs out.
    shown.push(prompt());
    advance(2000);

    // The refresher lists the device's inputs; a breath (once armed) continues.
    const refresher = screen.getByTestId("calibration-refresher");
    expect(refresher.querySelector("[data-testid=calibration-legend]")?.textContent).toMatch(/blow gently/);
    breath(0.8);
    advance(100);
    breath(0);
    advance(100);
    expect(screen.queryByTestId("calibration-refresher")).not.toBeNull(); // not armed yet
    advance(CONTINUE_ARM_MS);
    breath(0.8);
    advance(32);
    expect(screen.queryByTestId("calibration-refresher")).toBeNull();
    // The next block starts at once; the breath that continued does not answer its first prompt.
    const next = prompt();
    breath(0);
    advance(32);
    expect(shownPrompt()).toBe(next);

    // Block 2 by keys.
    for (let i = 0; i < 4; i += 1) {
      shown.push(prompt());
      advance(100);
      expect(press("ArrowUp")).toBe(false);
      advance(BLANK_MS);
    }

    // The end: a device action continues too.
    expect(screen.getByTestId("calibration-done")).toBeTruthy();
    advance(CONTINUE_ARM_MS);
    breath(-0.8);
    advance(32);
    const posted = response(submit);
    const trials = posted.trials as PromptedTrial[];
    expect(trials.map((t) => t.prompt)).toEqual(shown);
    expect(trials.map((t) => t.response)).toEqual([
      "hard_puff",
      "soft_sip",
      "hard_sip",
      null,
      "soft_puff",
      "soft_puff",
      "soft_puff",
      "soft_puff",
    ]);
    expect(trials.slice(4).map((t) => t.rt_ms)).toEqual([32 + 100, 100, 100, 100]); // the first was shown during the release
    expect(trials.slice(0, 3).every((t) => typeof t.rt_ms === "number" && t.rt_ms > 0)).toBe(true);
    const right = trials.filter((t) => t.response === t.prompt).length;
    expect(posted.attempts).toEqual([{ trials, accuracy: right / 8 }]);
    // Samples: the raw pressure from the prompt's start to the answer.
    const [hard, soft, late, timeout] = trials;
    expect(new Set(hard?.samples)).toEqual(new Set([0.3, 0.5, 0.8])); // the breath began with the prompt
    expect(hard?.samples?.at(-1)).toBe(0.8);
    expect(soft?.samples?.at(-1)).toBe(0);
    expect(soft?.samples).toContain(-0.25);
    expect(late?.samples?.[0]).toBe(0.25);
    expect(timeout?.samples?.every((v) => v === 0)).toBe(true);
    expect((timeout?.samples ?? []).length).toBeGreaterThan(100);
    expect(trials.every((t) => (t.samples ?? []).length <= 600)).toBe(true);
    expect(posted.training).toHaveLength(1);
    expect(posted.training[0]).toMatchObject({ prompt: practised, response: "hard_puff", attempt: 0 });
    expect(posted.training[0]?.samples).toContain(0.7);

    view.unmount();
    expect(vi.getTimerCount()).toBe(0); // the polling stops too
  });
});

describe("InterfaceCalibration: switches as gamepad buttons (internal model, head array)", () => {
  const HEAD_KEYS = { ArrowLeft: "left", a: "left", ArrowRight: "right", d: "right", " ": "back", b: "back" };
  const HEAD_TRUTH: Record<string, string> = { move_pos: "left", move_neg: "right", mode_next: "back" };
  const BUTTON: Record<string, number> = { left: 0, right: 1, back: 2 };

  it("continues from the mapping page and answers with a press, without samples", () => {
    const pads = fakePads();
    const { submit } = renderCalibration(
      "internal-model",
      {
        device: "head-array",
        modeSwitching: "unidirectional-cyclic",
        input: {
          device: "buttons",
          interface: "head-array",
          map: { "button:0": "left", "button:1": "right", "button:2": "back" },
          keys: HEAD_KEYS,
          useDeviceCheck: true,
          showSignal: false,
        },
        keys: HEAD_KEYS,
        labels: { ...LABELS, left: "left switch", right: "right switch", back: "back switch" },
        choices: ["left", "right", "back"],
        prompts: ["move_pos", "move_neg", "mode_next"],
        truth: HEAD_TRUTH,
        blocks: 1,
        trainingPrompts: 1,
      },
      new GamepadTracker(pads.source),
    );
    const hold = (...down: number[]) => pads.update(0, { buttons: Array.from({ length: 4 }, (_, k) => down.includes(k)) });
    const tap = (k: number) => {
      hold(k);
      advance(32);
      hold();
      advance(32);
    };
    pads.connect({ buttons: [true, false, false, false] }); // the press that wakes the pad
    advance(32);
    hold();
    advance(32);
    fireEvent.click(screen.getByTestId("calibration-start"));

    // The mapping page, with the buttons; a press before it is armed does nothing, one after continues.
    const rows = Array.from(screen.getByTestId("calibration-truth").querySelectorAll("tbody tr")).map((r) => r.textContent);
    expect(rows).toEqual([
      "move in the positive directionleft switchbutton 1← or A",
      "move in the negative directionright switchbutton 2→ or D",
      "switch to the next modeback switchbutton 3Space or B",
    ]);
    tap(2);
    expect(screen.queryByTestId("calibration-mapping")).not.toBeNull();
    hold(1); // pressed and let go while the page waits: no press counts after it
    advance(CONTINUE_ARM_MS);
    hold();
    advance(32);
    expect(screen.queryByTestId("calibration-mapping")).not.toBeNull();
    tap(2);
    expect(screen.queryByTestId("calibration-mapping")).toBeNull();

    // Practice: a press of f(a)'s button is right.
    const practised = prompt();
    tap(BUTTON[HEAD_TRUTH[practised] ?? ""] ?? -1);
    expect(screen.getByTestId("calibration-feedback").getAttribute("data-correct")).toBe("true");
    advance(FEEDBACK_MS);

    const shown: string[] = [];
    for (let i = 0; i < 3; i += 1) {
      shown.push(prompt());
      tap(BUTTON[HEAD_TRUTH[shown[i] ?? ""] ?? ""] ?? -1);
      expect(feedbackText()).toBeNull();
      advance(BLANK_MS);
    }
    advance(CONTINUE_ARM_MS);
    fireEvent.click(screen.getByTestId("continue"));
    const posted = response(submit);
    expect(posted.trials.map((t) => [t.prompt, t.response])).toEqual(shown.map((a) => [a, HEAD_TRUTH[a]]));
    expect(posted.attempts).toEqual([{ trials: posted.trials, accuracy: 1 }]);
    expect(posted.training).toMatchObject([{ prompt: practised, response: HEAD_TRUTH[practised], attempt: 0 }]);
    expect([...posted.trials, ...posted.training].every((t) => !("samples" in t))).toBe(true);
  });
});
