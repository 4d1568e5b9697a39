// @vitest-environment jsdom
import { act, cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import { manualFrames } from "../test/manualFrames";
import { AssistanceFeed } from "./assistanceFeed";
import { AssistancePanel } from "./AssistancePanel";

afterEach(cleanup);

function panel(hasInterface: boolean, blends = true) {
  const frames = manualFrames();
  const feed = new AssistanceFeed(frames);
  feed.start({ goalNames: ["mug", "box"], keys: { ArrowUp: "soft puff", ArrowDown: "soft sip" }, hasInterface, blends });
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

    act(() => {
      feed.push({ belief: [0.18, 0.82], inferredGoal: 1, alpha: 0.456, interface: null });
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
      feed.push({ belief: [0.5, 0.5], inferredGoal: 0, alpha: 0, interface: { phiM: "soft_sip", phiOut: "soft_puff", reason: "corrected" } });
      frames.run();
    });
    expect(note.textContent).toBe("Corrected: soft sip \u2192 soft puff");
  });
});
