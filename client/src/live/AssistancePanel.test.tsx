// @vitest-environment jsdom
import { act, cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import { manualFrames } from "../test/manualFrames";
import { AssistanceFeed } from "./assistanceFeed";
import { AssistancePanel } from "./AssistancePanel";
import { HUMAN_TURN, type TurnState } from "./turn";
import { AUTONOMY_TURN_COLOUR, HUMAN_TURN_COLOUR, mixColour } from "./turnLook";

/** `#rrggbb` as the DOM gives a style's colour back. */
function rgb(hex: string): string {
  const v = parseInt(hex.slice(1), 16);
  return `rgb(${(v >> 16) & 255}, ${(v >> 8) & 255}, ${v & 255})`;
}

afterEach(cleanup);

function panel(hasInterface: boolean, blends = true, takesTurns = false) {
  const frames = manualFrames();
  const feed = new AssistanceFeed(frames);
  feed.start({ goalNames: ["mug", "box"], keys: { ArrowUp: "soft puff", ArrowDown: "soft sip" }, hasInterface, blends, takesTurns });
  frames.run();
  render(<AssistancePanel feed={feed} />);
  return { feed, frames };
}

describe("the assistance panel", () => {
  it("has no alpha meter when the trial does not blend (arbitration none)", () => {
    panel(true, false);
    expect(screen.queryByRole("meter")).toBeNull();
    expect(screen.getByTestId("live-assistance-goal").textContent).toMatch(/none yet/);
  });

  it("shows alpha as a meter with its percentage, and the inferred goal with p(g*)", () => {
    const { feed, frames } = panel(false);
    const meter = screen.getByRole("meter");
    expect(screen.getByTestId("live-assistance").textContent).toMatch(/Robot assistance/);
    expect(meter.getAttribute("aria-valuenow")).toBe("0");
    expect(screen.getByTestId("live-assistance-goal").textContent).toMatch(/none yet/);
    expect(screen.queryByTestId("live-assistance-note")).toBeNull(); // no interface layer
    expect(screen.queryByTestId("live-turn")).toBeNull(); // no turn taking

    act(() => {
      feed.push({ belief: [0.18, 0.82], inferredGoal: 1, alpha: 0.456, interface: null, turn: null });
      frames.run();
    });
    expect(meter.getAttribute("aria-valuenow")).toBe("46");
    expect(meter.getAttribute("aria-valuetext")).toBe("46\u00a0%");
    expect((meter.firstElementChild as HTMLElement).style.width).toBe("46%");
    expect(screen.getByTestId("live-assistance").textContent).toContain("46\u00a0%");
    const goal = screen.getByTestId("live-assistance-goal");
    expect(goal.textContent).toBe("Inferred goal: box (p = 82\u00a0%)");
    expect(goal.getAttribute("data-goal-index")).toBe("1");
  });

  it("has a line for the interface layer's notes, which flash when it intervenes", () => {
    const { feed, frames } = panel(true);
    const note = screen.getByTestId("live-assistance-note");
    expect(note.getAttribute("aria-live")).toBe("polite");
    expect(note.textContent).toBe("\u00a0");
    act(() => {
      feed.push({
        belief: [0.5, 0.5],
        inferredGoal: 0,
        alpha: 0,
        interface: { phiM: "soft_sip", phiOut: "soft_puff", reason: "corrected" },
        turn: null,
      });
      frames.run();
    });
    expect(note.textContent).toBe("Corrected: soft sip \u2192 soft puff");
  });

  it("says whose turn it is in a polite live region, with the boundary's colour, from the participant's turn on", () => {
    const { feed, frames } = panel(false, true, true);
    const line = screen.getByTestId("live-turn");
    const text = screen.getByTestId("live-turn-text");
    const swatch = line.querySelector(".live-turn-swatch") as HTMLElement;
    expect(text.getAttribute("aria-live")).toBe("polite");
    expect(line.getAttribute("data-turn")).toBe("human");
    expect(text.textContent).toBe("Your turn");
    expect(swatch.style.borderColor).toBe(rgb(HUMAN_TURN_COLOUR));

    const at = (turn: TurnState) => {
      act(() => {
        feed.push({ belief: [0.5, 0.5], inferredGoal: 0, alpha: 0, interface: null, turn });
        frames.run();
      });
    };
    at({ turn: "countdown", countdownLeft: 1.4, countdownProgress: 0.6 });
    expect(line.getAttribute("data-turn")).toBe("countdown");
    expect(text.textContent).toBe("Robot's turn in 2\u00a0s");
    expect(swatch.style.borderColor).toBe(rgb(mixColour(HUMAN_TURN_COLOUR, AUTONOMY_TURN_COLOUR, 0.6)));
    at({ turn: "autonomy", countdownLeft: null, countdownProgress: 1 });
    expect(text.textContent).toBe("Robot's turn");
    expect(swatch.style.borderColor).toBe(rgb(AUTONOMY_TURN_COLOUR));
    at(HUMAN_TURN);
    expect(text.textContent).toBe("Your turn");
  });
});
