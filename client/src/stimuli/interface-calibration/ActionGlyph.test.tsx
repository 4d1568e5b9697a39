// @vitest-environment jsdom
import { cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import { ActionGlyph } from "./ActionGlyph";

afterEach(cleanup);

/** The x of the arrow's tip (the polygon's first point). */
function tip(): number {
  const points = screen.getByTestId("calibration-glyph").querySelector("polygon")?.getAttribute("points") ?? "";
  return Number(points.split(/[ ,]/)[0]);
}

describe("ActionGlyph", () => {
  it("draws the robot's motion along the mode's axis: + to the right, - to the left", () => {
    render(<ActionGlyph action="move_pos" label="move in the positive direction" />);
    const glyph = screen.getByRole("img", { name: "move in the positive direction" });
    expect(glyph.dataset.glyph).toBe("move_pos");
    expect(tip()).toBeGreaterThan(60);
    cleanup();
    render(<ActionGlyph action="move_neg" label="move in the negative direction" />);
    expect(tip()).toBeLessThan(60);
  });

  it("draws the mode step from the active mode to the next or the previous one", () => {
    render(<ActionGlyph action="mode_next" label="switch to the next mode" />);
    const active = () =>
      [...screen.getByTestId("calibration-glyph").querySelectorAll("rect")].findIndex((r) => r.classList.contains("active"));
    expect(active()).toBe(0);
    expect(tip()).toBe(60); // onto mode 2
    cleanup();
    render(<ActionGlyph action="mode_prev" label="switch to the previous mode" />);
    expect(active()).toBe(1);
    expect(tip()).toBe(22); // back onto mode 1
  });

  it("has no glyph for an interface-level action", () => {
    const { container } = render(<ActionGlyph action="soft_puff" label="Soft puff" />);
    expect(container.innerHTML).toBe("");
  });
});
