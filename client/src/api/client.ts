import { ApiError, NetworkError, normaliseErrorBody } from "./errors";
import type { Credentials, ExperimentSummary, ResultRequest, SessionState, StartSessionRequest, StartSessionResponse } from "./types";

export type FetchLike = (input: string, init?: RequestInit) => Promise<Response>;

/** Requests that get no answer within this time count as a network failure. */
const TIMEOUT_MS = 20_000;

async function request<T>(
  fetchImpl: FetchLike,
  method: "GET" | "POST",
  path: string,
  options: { body?: unknown; token?: string } = {},
): Promise<T> {
  const headers: Record<string, string> = { Accept: "application/json" };
  if (options.body !== undefined) headers["Content-Type"] = "application/json";
  if (options.token) headers["Authorization"] = `Bearer ${options.token}`;

  const controller = typeof AbortController === "undefined" ? null : new AbortController();
  const timer = controller ? setTimeout(() => controller.abort(), TIMEOUT_MS) : null;
  let response: Response;
  try {
    response = await fetchImpl(path, {
      method,
      headers,
      body: options.body === undefined ? undefined : JSON.stringify(options.body),
      signal: controller?.signal,
      credentials: "same-origin",
      cache: "no-store",
    });
  } catch (error) {
    throw new NetworkError(error instanceof Error ? error.message : String(error));
  } finally {
    if (timer !== null) clearTimeout(timer);
  }

  let parsed: unknown = null;
  let text = "";
  try {
    text = await response.text();
  } catch (error) {
    if (response.ok) throw new NetworkError(error instanceof Error ? error.message : String(error));
  }
  if (text) {
    try {
      parsed = JSON.parse(text) as unknown;
    } catch {
      parsed = null;
    }
  }
  if (!response.ok) {
    throw new ApiError(response.status, normaliseErrorBody(response.status, parsed, response.statusText));
  }
  if (parsed === null && text) {
    // A proxy's HTML page instead of JSON: treat like a server failure so it is retried.
    throw new ApiError(502, normaliseErrorBody(502, null, "Unexpected answer from the server"));
  }
  return parsed as T;
}

const enc = encodeURIComponent;

export interface Api {
  listExperiments(): Promise<ExperimentSummary[]>;
  startSession(slug: string, body: StartSessionRequest): Promise<StartSessionResponse>;
  getSession(creds: Credentials): Promise<SessionState>;
  postResult(creds: Credentials, body: ResultRequest): Promise<SessionState>;
}

export function createApi(fetchImpl: FetchLike = (input, init) => fetch(input, init)): Api {
  return {
    listExperiments: () => request<ExperimentSummary[]>(fetchImpl, "GET", "/api/experiments"),
    startSession: (slug, body) => request<StartSessionResponse>(fetchImpl, "POST", `/api/experiments/${enc(slug)}/sessions`, { body }),
    getSession: (creds) => request<SessionState>(fetchImpl, "GET", `/api/sessions/${enc(creds.session_id)}`, { token: creds.token }),
    postResult: (creds, body) =>
      request<SessionState>(fetchImpl, "POST", `/api/sessions/${enc(creds.session_id)}/results`, {
        body,
        token: creds.token,
      }),
  };
}
