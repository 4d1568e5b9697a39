// @vitest-environment jsdom
import { cleanup, render, screen } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it } from "vitest";
import type { Api } from "../api/client";
import { ApiError } from "../api/errors";
import type { ExperimentSummary, Trial } from "../api/types";
import { ALL_CUES } from "../stimuli/assistance-tuning/cues";
import { fakeApi, state, trial } from "../test/fakeApi";
import { FakeWebSocket } from "../test/fakeWebSocket";
import { makeQuestion, makeSpec } from "../test/specs";
import { ExperimentPicker } from "./ExperimentPicker";
import { SessionRunner } from "./SessionRunner";

/**
 * Every participant page has exactly one h1 naming it (WCAG 1.3.1 / 2.4.6; issue 13): a trial's
 * title when it has one, else the study's name; the thank-you, error and start pages their own.
 */

let restore: () => void;
beforeEach(() => {
  localStorage.clear();
  restore = FakeWebSocket.install();
  HTMLCanvasElement.prototype.getContext = (() => null) as never;
});
afterEach(() => {
  cleanup();
  restore();
});

function h1s(): HTMLElement[] {
  return [...document.querySelectorAll("h1")];
}

async function expectOneH1(name: string | RegExp) {
  // The accessible tree has it (visually hidden or not) and it names the page.
  const heading = await screen.findByRole("heading", { level: 1, name });
  expect(h1s()).toEqual([heading]);
}

async function showTrial(t: Trial) {
  const { api } = fakeApi({ get: async () => state(t) });
  render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
  await screen.findByTestId("trial");
}

const TRIALS: [string, Trial, string | RegExp][] = [
  [
    "a survey with a title",
    trial(
      0,
      makeSpec("survey", {
        title: "About you",
        questions: [makeQuestion({ id: "mood", type: "single", text: "Mood", options: ["good", "bad"] })],
      }),
    ),
    "About you",
  ],
  ["a text page without a title", trial(0, makeSpec("text-display", { text: "<p>Read this.</p>" })), "Demo study"],
  [
    "a text page whose own HTML has an h1",
    trial(0, makeSpec("text-display", { title: "Welcome", text: "<h1>Researcher heading</h1><p>Hi</p>" })),
    "Welcome",
  ],
  ["a text page with a blank title", trial(0, makeSpec("text-display", { title: "  ", text: "<p>Hi</p>" })), "Demo study"],
  ["the consent page", trial(0, makeSpec("consent", { title: "Consent", text: "<p>Do you agree?</p>" })), "Consent"],
  ["the consent page without a title", trial(0, makeSpec("consent", { text: "<p>Do you agree?</p>" })), "Demo study"],
  ["an image", trial(0, makeSpec("image", { src: "a.png", alt: "A robot" })), "Demo study"],
  [
    "an assistance tuning",
    trial(0, makeSpec("assistance-tuning", { title: "Tune the help", cues: [...ALL_CUES], speech: false })),
    "Tune the help",
  ],
  [
    "a live trial",
    trial(
      0,
      makeSpec("grid-world-modes", { title: "Modes", width: 4, height: 3, goalLocationX: 3, goalLocationY: 0, humanAgent: { x: 0, y: 0 } }),
      { active: true },
    ),
    "Modes",
  ],
  [
    "a live trial without a title",
    trial(0, makeSpec("grid-world-modes", { width: 4, height: 3, goalLocationX: 3, goalLocationY: 0, humanAgent: { x: 0, y: 0 } }), {
      active: true,
    }),
    "Demo study",
  ],
  [
    "a stimulus this build does not know",
    trial(0, { ...makeSpec("text-display", { text: "" }), stimulusType: "from-the-future" } as unknown as Trial["spec"]),
    "Demo study",
  ],
];

describe("one h1 on every participant page", () => {
  it.each(TRIALS)("%s", async (_name, t, name) => {
    await showTrial(t);
    await expectOneH1(name);
  });

  it("a researcher's h1 in a trial's HTML becomes an h2", async () => {
    await showTrial(TRIALS[2]![1]);
    expect(screen.getByRole("heading", { level: 2, name: "Researcher heading" })).toBeTruthy();
  });

  it("the thank-you page", async () => {
    const { api } = fakeApi({ get: async () => state(null) });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    await screen.findByTestId("completion");
    await expectOneH1("Thank you!");
  });

  it("a thank-you message with its own h1", async () => {
    const { api } = fakeApi({
      get: async () => state(null, { completion: { code: null, redirect_url: null, message: "<h1>Cheers</h1>" } }),
    });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    await screen.findByTestId("completion");
    await expectOneH1("Thank you!");
  });

  it("the error page", async () => {
    const { api } = fakeApi({
      start: async () => {
        throw new ApiError(409, { code: "already_participated", message: "You have already completed this study.", errors: [] });
      },
    });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    await screen.findByTestId("session-error");
    expect(h1s()).toHaveLength(1);
    expect(h1s()[0]?.textContent?.trim()).not.toBe("");
  });

  it("the loading page", async () => {
    const { api } = fakeApi({ start: () => new Promise(() => {}) });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    await screen.findByTestId("loading");
    await expectOneH1(/loading/i);
  });

  it("the start page: loading, a list, none, an invitation needed", async () => {
    const list: ExperimentSummary[] = [
      { slug: "a", name: "Study A", allow_anonymous: true },
      { slug: "b", name: "Study B", allow_anonymous: true },
    ] as ExperimentSummary[];
    const pending: Api = { ...fakeApi({}).api, listExperiments: () => new Promise(() => {}) };
    render(<ExperimentPicker search="" api={pending} />);
    await expectOneH1(/loading/i);
    cleanup();
    render(<ExperimentPicker search="" api={{ ...fakeApi({}).api, listExperiments: async () => list }} />);
    await expectOneH1("Choose a study");
    cleanup();
    render(<ExperimentPicker search="" api={{ ...fakeApi({}).api, listExperiments: async () => [] }} />);
    await expectOneH1("No study is open");
    cleanup();
    const invited = list.map((e) => ({ ...e, allow_anonymous: false }));
    render(<ExperimentPicker search="" api={{ ...fakeApi({}).api, listExperiments: async () => invited }} />);
    await expectOneH1(/open the link from your study invitation/i);
  });
});
