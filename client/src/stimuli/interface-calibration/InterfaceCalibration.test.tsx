// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type { JsonValue } from "../../api/types";
import { trial } from "../../test/fakeApi";
import { makeSpec, type SpecKeys } from "../../test/specs";
import { CONTINUE_ARM_MS, InterfaceCalibration } from "./InterfaceCalibration";
import type { PromptedTrial } from "./promptRun";
import { BLANK_MS } from "./usePromptRun";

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
const KEYS = { ArrowUp: "soft_puff", w: "soft_puff", ArrowDown: "soft_sip", s: "soft_sip", " ": "hard_puff", PageUp: "hard_puff", n: "hard_sip", PageDown: "hard_sip" };
const CHOICES = ["soft_puff", "soft_sip", "hard_puff", "hard_sip"];
const TASK_PROMPTS = ["move_pos", "move_neg", "mode_next", "mode_prev"];

type Protocol = SpecKeys<"interface-calibration">["protocol"];

function renderCalibration(protocol: Protocol, keys: Partial<SpecKeys<"interface-calibration">> = {}) {
  const spec = makeSpec("interface-calibration", {
    protocol,
    labels: LABELS,
    keys: KEYS,
    choices: CHOICES,
    prompts: protocol === "internal-model" ? TASK_PROMPTS : CHOICES,
    blocks: 2,
    timeLimit: 2,
    instructions: "<p>Practice with your device.</p>",
    ...keys,
  });
  const submit = vi.fn<(response: JsonValue) => void>();
  const view = render(<InterfaceCalibration trial={trial(0, spec)} spec={spec} filesBase="/files/demo/" submit={submit} busy={false} rejection={null} />);
  return { submit, view, spec };
}

const advance = (ms: number) => act(() => vi.advanceTimersByTime(ms));
const shownPrompt = () => screen.queryByTestId("calibration-prompt")?.getAttribute("data-prompt") ?? null;
/** Presses `key` on the page; true if its default (scrolling) was left alone. */
const press = (key: string, target: Element = document.body) => fireEvent.keyDown(target, { key });
const submitted = (submit: ReturnType<typeof renderCalibration>["submit"]): PromptedTrial[] => {
  const response = submit.mock.calls[0]?.[0] as { trials: PromptedTrial[] };
  return response.trials;
};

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
    expect(trials).toHaveLength(2 * TASK_PROMPTS.length);
    expect(trials.map((t) => t.prompt)).toEqual(shown);
    expectPermutationPerBlock(trials, TASK_PROMPTS);
    expect(trials.map((t) => t.response)).toEqual(["soft_sip", "hard_sip", null, "hard_puff", "soft_puff", "soft_puff", "soft_puff", "soft_puff"]);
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
