// @vitest-environment jsdom
import { cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import type { JsonValue, Question } from "../../api/types";
import { trial } from "../../test/fakeApi";
import { makeQuestion, makeSpec } from "../../test/specs";
import { Survey } from "./Survey";

afterEach(cleanup);

const tlx = (id: string, text: string, over: Partial<Question> = {}): Question =>
  makeQuestion({ id, type: "slider", text, min: 0, max: 100, step: 5, initial: 50, ...over });

function renderSurvey(questions: Question[]) {
  const spec = makeSpec("survey", { questions });
  const submit = vi.fn<(response: JsonValue) => void>();
  render(<Survey trial={trial(0, spec)} spec={spec} filesBase="/files/x/" submit={submit} busy={false} rejection={null} />);
  const sliders = screen.getAllByRole("slider") as HTMLInputElement[];
  return { submit, sliders, button: screen.getByTestId("continue") as HTMLButtonElement };
}

describe("required sliders (requireMovement)", () => {
  it("keeps the submit disabled, naming the slider, until every required slider was moved or set", () => {
    const { submit, sliders, button } = renderSurvey([tlx("mental", "Mental demand"), tlx("physical", "Physical demand")]);
    const [mental, physical] = sliders as [HTMLInputElement, HTMLInputElement];
    // Untouched: shown at their start, but no answer yet.
    expect(mental.value).toBe("50");
    expect(button.disabled).toBe(true);
    const hint = screen.getByTestId("continue-hint");
    expect(hint.textContent).toContain("Mental demand");
    expect(hint.textContent).toContain("1 more slider");
    expect(button.getAttribute("aria-describedby")).toBe(hint.id);
    fireEvent.click(button);
    expect(submit).not.toHaveBeenCalled();

    // Dragging one counts.
    fireEvent.change(mental, { target: { value: "70" } });
    expect(button.disabled).toBe(true);
    expect(screen.getByTestId("continue-hint").textContent).toContain("Physical demand");
    expect(screen.getByTestId("continue-hint").textContent).not.toContain("more");

    // Clicking the other at its current value counts too (no change event fires).
    fireEvent.click(physical);
    expect(button.disabled).toBe(false);
    expect(screen.queryByTestId("continue-hint")).toBeNull();
    fireEvent.click(button);
    expect(submit).toHaveBeenCalledWith({ answers: { mental: 70, physical: 50 } });
  });

  it("counts an arrow key, even at the end of the range", () => {
    const { submit, sliders, button } = renderSurvey([tlx("effort", "Effort", { initial: 100 })]);
    const [effort] = sliders as [HTMLInputElement];
    fireEvent.keyDown(effort, { key: "ArrowRight" });
    expect(button.disabled).toBe(false);
    fireEvent.click(button);
    expect(submit).toHaveBeenCalledWith({ answers: { effort: 100 } });
  });

  it("lets a slider with requireMovement false, or an optional one, be submitted untouched", () => {
    const { submit, button } = renderSurvey([
      tlx("still", "Still", { requireMovement: false }),
      tlx("free", "Free", { required: false }),
      tlx("untold", "Untold", { required: false, requireMovement: true }),
    ]);
    expect(button.disabled).toBe(false);
    fireEvent.click(button);
    // An optional slider that must be moved sends no answer untouched.
    expect(submit).toHaveBeenCalledWith({ answers: { still: 50, free: 50 } });
  });
});
