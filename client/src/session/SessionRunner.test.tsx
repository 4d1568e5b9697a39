// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen, waitFor } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it } from "vitest";
import { ApiError, NetworkError } from "../api/errors";
import type { Question, Trial } from "../api/types";
import { loadPending } from "../lib/storage";
import { fakeApi, state, trial } from "../test/fakeApi";
import { makeQuestion, makeSpec } from "../test/specs";
import { SessionRunner } from "./SessionRunner";

const questions: Question[] = [
  makeQuestion({ id: "name", type: "text", text: "Your name", required: false }),
  makeQuestion({ id: "mood", type: "single", text: "Mood", options: ["good", "bad"] }),
  makeQuestion({ id: "agree", type: "likert", text: "I like robots", points: 5, anchors: ["SD", "D", "N", "A", "SA"] }),
];
const surveyTrial = trial(0, makeSpec("survey", { title: "About you", questions, submitLabel: "Send" }));
const textTrial = trial(1, makeSpec("text-display", { text: "<p>Next</p>", continueLabel: "Onwards" }));

beforeEach(() => localStorage.clear());
afterEach(cleanup);

describe("SessionRunner", () => {
  it("blocks a survey with unanswered required questions and focuses the first one", async () => {
    const { api, calls } = fakeApi({ get: async () => state(surveyTrial), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    const button = await screen.findByTestId("continue");
    expect(button.textContent).toBe("Send");
    expect(screen.getByTestId("progress").getAttribute("aria-valuenow")).toBe("0");
    expect(screen.getByTestId("progress").getAttribute("aria-valuemax")).toBe("3");

    fireEvent.click(button);
    expect(calls.post).toHaveLength(0);
    expect(screen.getByTestId("question-mood").textContent).toMatch(/Please choose an answer/);
    expect(screen.getByTestId("question-agree").textContent).toMatch(/Please choose an answer/);
    expect(screen.getByTestId("question-name").textContent).not.toMatch(/Please/);
    expect(document.activeElement).toBe(screen.getByTestId("question-mood").querySelector("input"));

    fireEvent.click(screen.getByLabelText("good"));
    fireEvent.click(screen.getByLabelText(/^4/));
    fireEvent.click(screen.getByTestId("continue"));
    await screen.findByText("Next");
    expect(calls.post).toHaveLength(1);
    const body = calls.post[0];
    expect(body?.trial_index).toBe(0);
    expect(body?.trial_id).toBe("blocks[0].trials[0]");
    expect(body?.response).toEqual({ answers: { mood: "good", agree: 4 } });
    expect(typeof body?.rt_ms).toBe("number");
    expect(body?.client.viewport).toHaveLength(2);
    expect(screen.getByTestId("trial").getAttribute("data-trial-index")).toBe("1");
    expect(screen.getByTestId("trial").getAttribute("data-trial-type")).toBe("text-display");
  });

  it("keeps the answer through a network failure, shows the banner and retries now on request", async () => {
    let fail = true;
    const { api, calls } = fakeApi({
      get: async () => state(textTrial),
      post: async () => {
        if (fail) throw new NetworkError("offline");
        return state(null);
      },
    });
    render(<SessionRunner slug="demo" search="" api={api} />);
    fireEvent.click(await screen.findByTestId("continue"));
    const banner = await screen.findByTestId("network-error");
    expect(banner.getAttribute("role")).toBe("alert");
    expect(banner.textContent).toMatch(/Connection problem — your answers are kept\. Retrying in \d+ s…/);
    expect(loadPending("demo")?.body.trial_index).toBe(1);
    expect((screen.getByTestId("continue") as HTMLButtonElement).disabled).toBe(true);

    fail = false;
    await act(async () => {
      fireEvent.click(screen.getByTestId("retry-now"));
    });
    await screen.findByTestId("completion-code");
    expect(screen.getByTestId("completion-code").textContent).toBe("C0DE");
    expect(screen.queryByTestId("network-error")).toBeNull();
    expect(loadPending("demo")).toBeNull();
    expect(calls.post).toHaveLength(2);
    expect(calls.post[1]).toEqual(calls.post[0]);
  });

  it("shows the server's message and paths for a refused response", async () => {
    const refused = new ApiError(422, {
      code: "invalid_response",
      message: "Some answers are not valid.",
      errors: [{ path: "response.answers.mood", message: "must be one of the options offered" }],
    });
    const { api } = fakeApi({ get: async () => state(surveyTrial), post: async () => Promise.reject(refused) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    await screen.findByTestId("continue");
    fireEvent.click(screen.getByLabelText("bad"));
    fireEvent.click(screen.getByLabelText(/^2/));
    fireEvent.click(screen.getByTestId("continue"));
    const error = await screen.findByTestId("submit-error");
    expect(error.textContent).toMatch(/Some answers are not valid\./);
    expect(error.textContent).toMatch(/response\.answers\.mood/);
    await waitFor(() => expect(screen.getByTestId("question-mood").textContent).toMatch(/must be one of the options offered/));
    expect(loadPending("demo")).toBeNull();
    expect((screen.getByTestId("continue") as HTMLButtonElement).disabled).toBe(false);
  });

  it("posts {agreed:false} on decline and shows the completion message", async () => {
    const consent = trial(0, makeSpec("consent", { text: "<p>Consent?</p>", agreeLabel: "Yes", declineLabel: "No" }));
    const { api, calls } = fakeApi({
      get: async () => state(consent),
      post: async () => state(null, { status: "declined", completion: { code: null, redirect_url: null, message: "You declined." } }),
    });
    render(<SessionRunner slug="demo" search="" api={api} />);
    fireEvent.click(await screen.findByTestId("consent-decline"));
    await screen.findByText("You declined.");
    expect(calls.post[0]?.response).toEqual({ agreed: false });
    expect(screen.queryByTestId("completion-code")).toBeNull();
  });

  it("shows the message of a refused start", async () => {
    const refused = new ApiError(409, { code: "already_participated", message: "You have already completed this study.", errors: [] });
    const { api } = fakeApi({ start: async () => Promise.reject(refused) });
    render(<SessionRunner slug="demo" search="?PROLIFIC_PID=p" api={api} />);
    const box = await screen.findByTestId("session-error");
    expect(box.getAttribute("data-code")).toBe("already_participated");
    expect(box.textContent).toMatch(/You have already completed this study\./);
  });

  it("keeps the continue button of a media trial disabled until the media ended", async () => {
    const video = trial(0, makeSpec("video", { src: "media/robot.webm" }));
    const { api, calls } = fakeApi({ get: async () => state(video), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    const button = (await screen.findByTestId("continue")) as HTMLButtonElement;
    const el = screen.getByTestId("stimulus-video") as HTMLVideoElement;
    expect(el.getAttribute("src")).toBe("/files/demo/media/robot.webm");
    expect(button.disabled).toBe(true);
    fireEvent.ended(el);
    expect(button.disabled).toBe(false);
    fireEvent.click(button);
    await screen.findByText("Next");
    expect(calls.post[0]?.response).toEqual({ answers: {}, media: { ended: true, played_s: 0 } });
  });

  it("lets the participant continue when a video fails to load", async () => {
    const video = trial(0, makeSpec("video", { src: "missing.mp4" }));
    const { api, calls } = fakeApi({ get: async () => state(video), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    const button = (await screen.findByTestId("continue")) as HTMLButtonElement;
    fireEvent.error(screen.getByTestId("stimulus-video"));
    expect(screen.getByTestId("media-error").textContent).toMatch(/could not be loaded/);
    expect(button.disabled).toBe(false);
    fireEvent.click(button);
    await screen.findByText("Next");
    expect(calls.post[0]?.response).toEqual({ answers: {}, media: { ended: false, played_s: 0 } });
  });

  it("continues an anyKey trial on a key press", async () => {
    const anyKey = trial(0, makeSpec("text-display", { text: "Press", continueWith: "anyKey" }));
    const { api, calls } = fakeApi({ get: async () => state(anyKey), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    expect((await screen.findByTestId("continue")).textContent).toMatch(/Press any key/);
    fireEvent.keyDown(window, { key: "Shift" });
    expect(calls.post).toHaveLength(0);
    fireEvent.keyDown(window, { key: "x" });
    await screen.findByText("Next");
    expect(calls.post).toHaveLength(1);
  });

  it("says plainly that an active trial of a type this build does not know cannot be simulated, and skips it", async () => {
    const future = { ...makeSpec("text-display", { text: "" }), stimulusType: "hovercraft-world" } as unknown as Trial["spec"];
    const active = trial(0, future, { active: true });
    const { api, calls } = fakeApi({ get: async () => state(active), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    expect((await screen.findByTestId("active-placeholder")).textContent).toMatch(/not available yet in this build/);
    fireEvent.click(screen.getByTestId("continue"));
    await waitFor(() => expect(calls.post[0]?.response).toEqual({ skipped: true }));
  });

  it("continues an image with durationMs by itself, resolving its src against files_base", async () => {
    const image = trial(0, makeSpec("image", { src: "media/robot.png", alt: "A robot", durationMs: 50 }));
    const { api, calls } = fakeApi({ get: async () => state(image), post: async () => state(textTrial) });
    render(<SessionRunner slug="demo" search="" api={api} />);
    const img = await screen.findByTestId("stimulus-image");
    expect(img.getAttribute("src")).toBe("/files/demo/media/robot.png");
    expect(screen.queryByTestId("continue")).toBeNull();
    await screen.findByText("Next");
    expect(calls.post).toHaveLength(1);
    expect(calls.post[0]?.response).toEqual({ answers: {} });
    expect(calls.post[0]?.rt_ms).toBeGreaterThanOrEqual(40);
  });
});
