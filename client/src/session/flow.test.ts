// @vitest-environment jsdom
import { beforeEach, describe, expect, it } from "vitest";
import { ApiError } from "../api/errors";
import { loadCredentials, loadPending, pendingKey, savePending, credentialsKey, startKeyKey } from "../lib/storage";
import { fakeApi, state, trial } from "../test/fakeApi";
import { makeSpec } from "../test/specs";
import { startOrResume, stopFromError } from "./flow";

const direct = <T>(fn: () => Promise<T>) => fn();
const survey = trial(1, makeSpec("survey", {}));

beforeEach(() => localStorage.clear());

describe("startOrResume", () => {
  it("starts with every query parameter and no stored credentials, then stores them", async () => {
    const { api, calls } = fakeApi({ get: async () => state(survey) });
    const started = await startOrResume(api, "demo", "?PROLIFIC_PID=p1&STUDY_ID=x", direct);
    expect(calls.start).toEqual([
      { url_params: { PROLIFIC_PID: "p1", STUDY_ID: "x" }, resume: null, start_key: expect.stringMatching(/^[A-Za-z0-9_-]{32}$/) },
    ]);
    expect(started.state.trial?.trial_index).toBe(1);
    expect(loadCredentials("demo")).toEqual({ session_id: "s1", token: "t1" });
    expect(JSON.parse(localStorage.getItem("remotehri:demo") ?? "{}")).toEqual({ session_id: "s1", token: "t1" });
  });

  it("re-sends the key of a start whose answer was lost, and forgets it once answered", async () => {
    const lost = new ApiError(503, { code: "server_error", message: "down", errors: [] });
    const failing = fakeApi({ start: async () => Promise.reject(lost) });
    await expect(startOrResume(failing.api, "demo", "?PROLIFIC_PID=p1", direct)).rejects.toBe(lost);
    const { api, calls } = fakeApi({ get: async () => state(survey) });
    await startOrResume(api, "demo", "?PROLIFIC_PID=p1", direct);
    expect(calls.start[0]?.start_key).toBe(failing.calls.start[0]?.start_key);
    expect(localStorage.getItem(startKeyKey("demo"))).toBeNull();
    const again = fakeApi({ get: async () => state(survey) });
    await startOrResume(again.api, "demo", "?PROLIFIC_PID=p1", direct);
    expect(again.calls.start[0]?.start_key).not.toBe(calls.start[0]?.start_key);
  });

  it("offers stored credentials for resuming", async () => {
    localStorage.setItem(credentialsKey("demo"), JSON.stringify({ session_id: "s1", token: "t1" }));
    const { api, calls } = fakeApi({ get: async () => state(survey) });
    await startOrResume(api, "demo", "", direct);
    expect(calls.start[0]?.resume).toEqual({ session_id: "s1", token: "t1" });
  });

  it("re-sends a pending result of the same session before anything else", async () => {
    const body = {
      trial_index: 0,
      trial_id: "t0",
      response: {},
      rt_ms: 12,
      client: { user_agent: "x", viewport: [1, 1] as [number, number] },
    };
    savePending("demo", { session_id: "s1", body });
    const { api, calls } = fakeApi({ post: async () => state(survey) });
    const started = await startOrResume(api, "demo", "", direct);
    expect(calls.post).toEqual([body]);
    expect(calls.get).toEqual([]);
    expect(started.state.trial?.trial_index).toBe(1);
    expect(localStorage.getItem(pendingKey("demo"))).toBeNull();
  });

  it("drops a pending result the server refused and reports it on that trial", async () => {
    const body = {
      trial_index: 1,
      trial_id: "t1",
      response: {},
      rt_ms: 1,
      client: { user_agent: "x", viewport: [1, 1] as [number, number] },
    };
    savePending("demo", { session_id: "s1", body });
    const refused = new ApiError(422, {
      code: "invalid_response",
      message: "Missing answers",
      errors: [{ path: "response.answers.q1", message: "required" }],
    });
    const { api } = fakeApi({ post: async () => Promise.reject(refused), get: async () => state(survey) });
    const started = await startOrResume(api, "demo", "", direct);
    expect(loadPending("demo")).toBeNull();
    expect(started.rejection).toEqual({
      trialIndex: 1,
      message: "Missing answers",
      errors: [{ path: "response.answers.q1", message: "required" }],
    });
  });

  it("keeps a pending result when the server did not answer", async () => {
    const body = {
      trial_index: 1,
      trial_id: "t1",
      response: {},
      rt_ms: 1,
      client: { user_agent: "x", viewport: [1, 1] as [number, number] },
    };
    savePending("demo", { session_id: "s1", body });
    const down = new ApiError(503, { code: "server_error", message: "down", errors: [] });
    const { api } = fakeApi({ post: async () => Promise.reject(down) });
    await expect(startOrResume(api, "demo", "", direct)).rejects.toBe(down);
    expect(loadPending("demo")).not.toBeNull();
  });

  it("discards a pending result of another session", async () => {
    savePending("demo", {
      session_id: "old",
      body: { trial_index: 0, trial_id: "t", response: {}, rt_ms: 1, client: { user_agent: "", viewport: [0, 0] } },
    });
    const { api, calls } = fakeApi({ get: async () => state(survey) });
    await startOrResume(api, "demo", "", direct);
    expect(calls.post).toEqual([]);
    expect(loadPending("demo")).toBeNull();
  });

  it("forgets credentials the server no longer accepts and starts afresh", async () => {
    localStorage.setItem(credentialsKey("demo"), JSON.stringify({ session_id: "gone", token: "x" }));
    let n = 0;
    const { api, calls } = fakeApi({
      start: async () => ({ session_id: n++ === 0 ? "gone" : "s2", token: "t2", resumed: false }),
      get: async (creds) => {
        if (creds.session_id === "gone") throw new ApiError(401, { code: "unauthorized", message: "bad token", errors: [] });
        return state(survey, { session_id: "s2" });
      },
    });
    const started = await startOrResume(api, "demo", "", direct);
    expect(calls.start.map((b) => b.resume)).toEqual([{ session_id: "gone", token: "x" }, null]);
    expect(started.creds.session_id).toBe("s2");
  });

  it("does not work around a blocked restart", async () => {
    localStorage.setItem(credentialsKey("demo"), JSON.stringify({ session_id: "s1", token: "t1" }));
    const blocked = new ApiError(409, { code: "resume_blocked", message: "You cannot restart this study.", errors: [] });
    const { api, calls } = fakeApi({ start: async () => Promise.reject(blocked) });
    await expect(startOrResume(api, "demo", "", direct)).rejects.toBe(blocked);
    expect(calls.start).toHaveLength(1);
    const stop = stopFromError(blocked);
    expect(stop.code).toBe("resume_blocked");
    expect(stop.message).toBe("You cannot restart this study.");
  });

  it("tells a participant whose study is open elsewhere to go on there, without a reload", () => {
    const elsewhere = new ApiError(409, { code: "started_elsewhere", message: "Please continue it there.", errors: [] });
    const stop = stopFromError(elsewhere);
    expect(stop).toMatchObject({ code: "started_elsewhere", title: "This study is open elsewhere", canReload: false });
  });
});
