// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen, within } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import type { JsonValue } from "../../api/types";
import { trial } from "../../test/fakeApi";
import { makeSpec, type SpecKeys } from "../../test/specs";
import { AssistanceTuning } from "./AssistanceTuning";
import { ALL_CUES } from "./cues";

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

function renderTuning(keys: Partial<SpecKeys<"assistance-tuning">> = {}, busy = false) {
  const spec = makeSpec("assistance-tuning", { cues: [...ALL_CUES], speech: false, ...keys });
  const submit = vi.fn<(response: JsonValue) => void>();
  const view = render(
    <AssistanceTuning trial={trial(0, spec)} spec={spec} filesBase="/files/demo/" submit={submit} busy={busy} rejection={null} />,
  );
  return { submit, view };
}

const given = () => Array.from(screen.queryByTestId("tuning-cues")?.querySelectorAll("li") ?? []).map((li) => li.getAttribute("data-cue"));
const button = (cue: string) => screen.getByTestId(`tuning-cue-${cue}`);
const continueButton = () => screen.getByTestId("continue") as HTMLButtonElement;

describe("AssistanceTuning", () => {
  it("shows the researcher's text (sanitised) and one button per allowed cue with its number key", () => {
    renderTuning({ text: "<p>Too much help?</p><script>alert(1)</script>", cues: ["more", "little_less"] });
    expect(screen.getByTestId("tuning-text").innerHTML).toBe("<p>Too much help?</p>");
    expect(button("more").textContent).toBe("1More");
    expect(button("little_less").textContent).toBe("2A little less");
    expect(screen.queryByTestId("tuning-cue-less")).toBeNull();
    expect(screen.queryByTestId("tuning-speech")).toBeNull();
  });

  it("takes cues from clicks and number keys, in order, undoes the last and submits them", () => {
    const { submit } = renderTuning();
    fireEvent.click(button("more"));
    fireEvent.keyDown(window, { key: "4" });
    fireEvent.keyDown(window, { key: "2" });
    fireEvent.keyDown(window, { key: "2", repeat: true }); // a held key gives one cue
    fireEvent.keyDown(window, { key: "9" });
    expect(given()).toEqual(["more", "little_less", "less"]);
    expect(screen.getByTestId("tuning-count").textContent).toBe("(3)");
    expect(
      within(screen.getByTestId("tuning-cues"))
        .getAllByRole("listitem")
        .map((li) => li.textContent),
    ).toEqual(["More", "A little less", "Less"]);

    fireEvent.click(screen.getByTestId("tuning-undo"));
    expect(given()).toEqual(["more", "little_less"]);
    fireEvent.keyDown(window, { key: "3" });
    fireEvent.click(continueButton());
    expect(submit).toHaveBeenCalledWith({ cues: ["more", "little_less", "little_more"] });
  });

  it("numbers keys after the allowed cues only", () => {
    renderTuning({ cues: ["less", "little_more"] });
    fireEvent.keyDown(window, { key: "1" });
    fireEvent.keyDown(window, { key: "2" });
    fireEvent.keyDown(window, { key: "3" });
    expect(given()).toEqual(["less", "little_more"]);
  });

  it("enables the continuation once minCues are given", () => {
    const { submit } = renderTuning({ minCues: 2 });
    expect(continueButton().disabled).toBe(true);
    expect(screen.getByTestId("continue-hint").textContent).toBe("Please ask for 2 changes to continue.");
    fireEvent.click(button("less"));
    expect(continueButton().disabled).toBe(true);
    expect(screen.getByTestId("continue-hint").textContent).toBe("Please ask for 1 more to continue.");
    fireEvent.click(button("less"));
    expect(continueButton().disabled).toBe(false);
    expect(screen.queryByTestId("continue-hint")).toBeNull();
    fireEvent.click(screen.getByTestId("tuning-undo"));
    expect(continueButton().disabled).toBe(true);
    fireEvent.click(continueButton());
    expect(submit).not.toHaveBeenCalled();
  });

  it("takes no cue beyond maxCues, and keeps focus on the button that gave the last", () => {
    const { submit } = renderTuning({ maxCues: 2 });
    const more = button("more");
    more.focus();
    fireEvent.click(more);
    fireEvent.click(more);
    expect(screen.getByTestId("tuning-full").textContent).toMatch(/most changes for now \(2 changes\)/);
    expect(more.getAttribute("aria-disabled")).toBe("true");
    expect(document.activeElement).toBe(more);
    fireEvent.click(button("less"));
    fireEvent.keyDown(window, { key: "2" });
    expect(given()).toEqual(["more", "more"]);
    fireEvent.click(screen.getByTestId("tuning-undo"));
    expect(screen.queryByTestId("tuning-full")).toBeNull();
    fireEvent.keyDown(window, { key: "2" });
    fireEvent.click(continueButton());
    expect(submit).toHaveBeenCalledWith({ cues: ["more", "less"] });
  });

  it("undo does nothing without cues, and the continuation always is a button (number keys give cues)", () => {
    const { submit } = renderTuning({ continueWith: "anyKey" });
    const undo = screen.getByTestId("tuning-undo");
    expect(undo.getAttribute("aria-disabled")).toBe("true");
    fireEvent.click(undo);
    fireEvent.keyDown(window, { key: "1" });
    expect(submit).not.toHaveBeenCalled();
    expect(continueButton().getAttribute("data-continue-with")).toBe("button");
    expect(given()).toEqual(["more"]);
  });

  it("is all disabled while the result is being sent", () => {
    renderTuning({}, true);
    expect((button("more") as HTMLButtonElement).disabled).toBe(true);
    fireEvent.keyDown(window, { key: "1" });
    expect(given()).toEqual([]);
    expect(continueButton().disabled).toBe(true);
  });
});

/** A stand-in for the browser's SpeechRecognition: the test says what was heard. */
class FakeRecognition {
  static last: FakeRecognition | null = null;
  continuous = false;
  interimResults = true;
  lang = "";
  maxAlternatives = 1;
  started = 0;
  aborted = false;
  onresult: ((event: unknown) => void) | null = null;
  onerror: ((event: { error: string }) => void) | null = null;
  onend: (() => void) | null = null;
  constructor() {
    FakeRecognition.last = this;
  }
  start() {
    this.started += 1;
  }
  abort() {
    this.aborted = true;
  }
  hear(...alternatives: string[]) {
    const result = Object.assign(
      alternatives.map((transcript) => ({ transcript })),
      { isFinal: true },
    );
    act(() => this.onresult?.({ resultIndex: 0, results: [result] }));
  }
}

describe("AssistanceTuning with speech", () => {
  it("offers nothing about speech where the browser cannot listen", () => {
    renderTuning({ speech: true });
    expect(screen.queryByTestId("tuning-speech")).toBeNull();
    expect(screen.queryByText(/say/i)).toBeNull();
  });

  it("listens while 'Say it' is on and maps what it hears to cues", () => {
    vi.stubGlobal("webkitSpeechRecognition", FakeRecognition);
    const { view } = renderTuning({ speech: true, cues: ["more", "less", "little_more"] });
    const toggle = screen.getByTestId("tuning-speech");
    expect(toggle.getAttribute("aria-pressed")).toBe("false");
    fireEvent.click(toggle);
    expect(toggle.getAttribute("aria-pressed")).toBe("true");
    const recognition = FakeRecognition.last;
    expect(recognition?.continuous).toBe(true);
    expect(recognition?.started).toBe(1);

    recognition?.hear("a little more");
    recognition?.hear("little less", "bit less"); // not an allowed cue
    recognition?.hear("Less");
    expect(given()).toEqual(["little_more", "less"]);
    expect(screen.getByTestId("tuning-speech-status").textContent).toMatch(/Heard: “Less”/);

    // Recognition stops after a pause; listening goes on.
    act(() => recognition?.onend?.());
    expect(recognition?.started).toBe(2);

    fireEvent.click(toggle);
    expect(recognition?.aborted).toBe(true);
    view.unmount();
  });

  it("turns listening off and says why when the microphone is refused", () => {
    vi.stubGlobal("SpeechRecognition", FakeRecognition);
    renderTuning({ speech: true });
    fireEvent.click(screen.getByTestId("tuning-speech"));
    act(() => FakeRecognition.last?.onerror?.({ error: "not-allowed" }));
    expect(screen.getByTestId("tuning-speech").getAttribute("aria-pressed")).toBe("false");
    expect(screen.getByTestId("tuning-speech-status").textContent).toMatch(/not possible here/);
  });
});
