import type { Api } from "../api/client";
import { ApiError, NetworkError } from "../api/errors";
import type { Credentials, ErrorItem, SessionState } from "../api/types";
import { clearCredentials, clearPending, clearStartKey, loadCredentials, loadPending, loadStartKey, saveCredentials } from "../lib/storage";
import { queryParams } from "../lib/urls";
import type { Stop } from "./StopMessage";

/** Runs a request with automatic retries on network failures and 5xx. */
export type WithRetry = <T>(fn: () => Promise<T>) => Promise<T>;

export interface Started {
  creds: Credentials;
  state: SessionState;
  /** A result re-sent from an earlier page load that the server refused. */
  rejection: { trialIndex: number; message: string; errors: ErrorItem[] } | null;
}

function isStaleCredentialsError(error: unknown): boolean {
  return error instanceof ApiError && (error.status === 401 || error.status === 403 || error.status === 404);
}

/**
 * Starts or resumes the session of `slug`: stored credentials are offered for resuming,
 * a result left pending by an earlier page load is re-sent first, then the state is read.
 */
export async function startOrResume(api: Api, slug: string, search: string, withRetry: WithRetry): Promise<Started> {
  const urlParams = queryParams(search);
  let stored = loadCredentials(slug);

  for (let round = 0; ; round += 1) {
    let creds: Credentials;
    try {
      const startKey = loadStartKey(slug);
      const started = await withRetry(() => api.startSession(slug, { url_params: urlParams, resume: stored, start_key: startKey }));
      creds = { session_id: started.session_id, token: started.token };
    } catch (error) {
      // Credentials the server no longer knows: forget them and start afresh, once.
      if (round === 0 && stored !== null && error instanceof ApiError && error.status !== 409 && error.status < 500) {
        clearCredentials(slug);
        stored = null;
        continue;
      }
      throw error;
    }
    saveCredentials(slug, creds);
    clearStartKey(slug);

    let rejection: Started["rejection"] = null;
    const pending = loadPending(slug);
    if (pending && pending.session_id === creds.session_id) {
      try {
        const state = await withRetry(() => api.postResult(creds, pending.body));
        clearPending(slug);
        return { creds, state, rejection: null };
      } catch (error) {
        if (!(error instanceof ApiError) || error.status >= 500) throw error;
        // The server answered: the pending result is settled either way.
        clearPending(slug);
        rejection = { trialIndex: pending.body.trial_index, message: error.detail.message, errors: error.detail.errors };
      }
    } else if (pending) {
      clearPending(slug); // left from another session
    }

    try {
      const state = await withRetry(() => api.getSession(creds));
      if (rejection && state.trial?.trial_index !== rejection.trialIndex) rejection = null;
      return { creds, state, rejection };
    } catch (error) {
      if (round === 0 && isStaleCredentialsError(error)) {
        clearCredentials(slug);
        stored = null;
        continue;
      }
      throw error;
    }
  }
}

/** What to show when a session cannot start or go on. */
export function stopFromError(error: unknown): Stop {
  if (error instanceof ApiError) {
    const { code, message, errors } = error.detail;
    switch (code) {
      case "already_participated":
        return { code, title: "You have already taken part", message, errors, canReload: false };
      case "started_elsewhere":
        return { code, title: "This study is open elsewhere", message, errors, canReload: false };
      case "resume_blocked":
        return { code, title: "This study cannot be started again", message, errors, canReload: false };
      case "not_found":
        return { code, title: "Study not found", message, errors, canReload: false };
      case "unauthorized":
        return { code, title: "Your session could not be verified", message, errors, canReload: true };
      case "session_ended":
        return { code, title: "This session has ended", message, errors, canReload: false };
      default:
        return { code, title: "Something went wrong", message, errors, canReload: true };
    }
  }
  if (error instanceof NetworkError) {
    return { code: "network", title: "No connection", message: "The study server could not be reached.", errors: [], canReload: true };
  }
  return {
    code: "client_error",
    title: "Something went wrong",
    message: error instanceof Error ? error.message : String(error),
    errors: [],
    canReload: true,
  };
}
