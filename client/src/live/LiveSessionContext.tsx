import { createContext, useContext } from "react";
import type { Credentials, SessionState } from "../api/types";

/** What a live trial needs from the session around it. */
export interface LiveSession {
  creds: Credentials;
  /** Show the state that follows (the `done.state` of a finished live trial). */
  advance: (state: SessionState) => void;
  /** Re-read the session from the server (the trial is not current any more). */
  refresh: () => void;
  /** The session cannot go on in this page (bad credentials). */
  unauthorized: (message: string) => void;
}

export const LiveSessionContext = createContext<LiveSession | null>(null);

export function useLiveSession(): LiveSession | null {
  return useContext(LiveSessionContext);
}
