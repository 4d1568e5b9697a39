import type { Api } from "../api/client";
import type { Credentials, ResultRequest, SessionState, StartSessionRequest, Trial } from "../api/types";

export function trial(index: number, spec: Trial["spec"], over: Partial<Trial> = {}): Trial {
  return {
    trial_index: index,
    trial_id: `blocks[0].trials[${index}]`,
    trial_type: spec.stimulusType,
    block_name: null,
    active: false,
    spec,
    ...over,
  };
}

export function state(t: Trial | null, over: Partial<SessionState> = {}): SessionState {
  return {
    session_id: "s1",
    status: t ? "active" : "completed",
    experiment: { slug: "demo", name: "Demo study", files_base: "/files/demo/" },
    trial_index: t?.trial_index ?? 3,
    trial_count: 3,
    trial: t,
    completion: t ? null : { code: "C0DE", redirect_url: null, message: "Thanks!" },
    ...over,
  };
}

export interface Calls {
  start: StartSessionRequest[];
  get: Credentials[];
  post: ResultRequest[];
}

/** An Api whose answers the test decides; every call is recorded. */
export function fakeApi(handlers: {
  start?: (body: StartSessionRequest) => Promise<{ session_id: string; token: string; resumed: boolean }>;
  get?: (creds: Credentials) => Promise<SessionState>;
  post?: (body: ResultRequest) => Promise<SessionState>;
}): { api: Api; calls: Calls } {
  const calls: Calls = { start: [], get: [], post: [] };
  const api: Api = {
    listExperiments: async () => [],
    startSession: async (_slug, body) => {
      calls.start.push(body);
      return handlers.start ? handlers.start(body) : { session_id: "s1", token: "t1", resumed: false };
    },
    getSession: async (creds) => {
      calls.get.push(creds);
      if (!handlers.get) throw new Error("unexpected GET");
      return handlers.get(creds);
    },
    postResult: async (_creds, body) => {
      calls.post.push(body);
      if (!handlers.post) throw new Error("unexpected POST");
      return handlers.post(body);
    },
  };
  return { api, calls };
}
