import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import { createApi, type Api } from "../api/client";
import { ApiError, isRetryable } from "../api/errors";
import type { Credentials, JsonValue, ResultRequest, SessionState, Trial } from "../api/types";
import { NetworkBanner } from "../components/NetworkBanner";
import { StudyNameContext } from "../components/StudyName";
import { LiveSessionContext, type LiveSession } from "../live/LiveSessionContext";
import { ProgressBar } from "../components/ProgressBar";
import { retryUntilAnswered, WakeableSleep } from "../lib/backoff";
import { clearPending, savePending } from "../lib/storage";
import { clientInfo } from "./clientInfo";
import { Completion } from "./Completion";
import { InputGate, isTouchOnly } from "./InputNotice";
import { startOrResume, stopFromError } from "./flow";
import { StopMessage, type Stop } from "./StopMessage";
import { TrialView } from "./TrialView";

type Phase = { kind: "loading" } | { kind: "ready"; state: SessionState } | { kind: "stopped"; stop: Stop };

interface Rejection {
  trialIndex: number;
  message: string;
  errors: { path: string; message: string }[];
}

interface SessionRunnerProps {
  slug: string;
  search: string;
  api?: Api;
  /** Whether this is a touch-only device (tests replace the browser's media queries). */
  detectTouchOnly?: () => boolean;
}

const defaultApi = createApi();

/** Starts or resumes the session of one experiment and runs its trials to the end. */
export function SessionRunner({ slug, search, api = defaultApi, detectTouchOnly = isTouchOnly }: SessionRunnerProps) {
  const [phase, setPhase] = useState<Phase>({ kind: "loading" });
  const [busy, setBusy] = useState(false);
  const [rejection, setRejection] = useState<Rejection | null>(null);
  const [banner, setBanner] = useState<{ deadline: number | null } | null>(null);
  const sleeper = useMemo(() => new WakeableSleep(), []);
  const alive = useRef(true);
  const busyRef = useRef(false);
  const credsRef = useRef<Credentials | null>(null);

  const withRetry = useCallback(
    <T,>(fn: () => Promise<T>): Promise<T> =>
      retryUntilAnswered(fn, {
        isRetryable,
        sleep: sleeper.sleep,
        cancelled: () => !alive.current,
        onWait: (wait) => {
          if (!alive.current) return;
          if (wait) setBanner({ deadline: wait.deadline });
          else setBanner((b) => (b ? { deadline: null } : null));
        },
      }).finally(() => {
        if (alive.current) setBanner(null);
      }),
    [sleeper],
  );

  useEffect(() => {
    alive.current = true;
    let cancelled = false;
    setPhase({ kind: "loading" });
    startOrResume(api, slug, search, withRetry).then(
      (started) => {
        if (cancelled) return;
        credsRef.current = started.creds;
        setRejection(started.rejection);
        setPhase({ kind: "ready", state: started.state });
      },
      (error: unknown) => {
        if (!cancelled) setPhase({ kind: "stopped", stop: stopFromError(error) });
      },
    );
    return () => {
      cancelled = true;
      alive.current = false;
      sleeper.wakeNow();
    };
  }, [api, slug, search, withRetry, sleeper]);

  useEffect(() => {
    if (phase.kind === "ready") document.title = phase.state.experiment.name;
  }, [phase]);

  const refresh = useCallback(
    async (creds: Credentials) => {
      const state = await withRetry(() => api.getSession(creds));
      if (alive.current) setPhase({ kind: "ready", state });
      return state;
    },
    [api, withRetry],
  );

  const submit = useCallback(
    (trial: Trial, response: JsonValue, rtMs: number) => {
      const creds = credsRef.current;
      if (busyRef.current || !creds) return;
      busyRef.current = true;
      setBusy(true);
      setRejection(null);
      const body: ResultRequest = {
        trial_index: trial.trial_index,
        trial_id: trial.trial_id,
        response,
        rt_ms: Number.isFinite(rtMs) ? rtMs : null,
        client: clientInfo(),
      };
      // Kept until the server answered: a reload re-sends it.
      savePending(slug, { session_id: creds.session_id, body });

      const settle = async () => {
        try {
          const next = await withRetry(() => api.postResult(creds, body));
          clearPending(slug);
          if (alive.current) setPhase({ kind: "ready", state: next });
        } catch (error) {
          if (!alive.current) return;
          if (!(error instanceof ApiError)) {
            setRejection({ trialIndex: trial.trial_index, message: "Your answer could not be sent.", errors: [] });
            return;
          }
          clearPending(slug);
          const { code, message, errors } = error.detail;
          if (code === "unauthorized" || error.status === 401) {
            setPhase({ kind: "stopped", stop: stopFromError(error) });
          } else if (code === "out_of_order" || code === "session_ended" || error.status === 409) {
            // The server is elsewhere in the session than this page: show where it is.
            const state = await refresh(creds);
            if (state.trial?.trial_index === trial.trial_index) setRejection({ trialIndex: trial.trial_index, message, errors });
          } else {
            setRejection({ trialIndex: trial.trial_index, message, errors });
          }
        }
      };
      settle()
        .catch((error: unknown) => {
          if (alive.current) setPhase({ kind: "stopped", stop: stopFromError(error) });
        })
        .finally(() => {
          busyRef.current = false;
          if (alive.current) setBusy(false);
        });
    },
    [api, slug, withRetry, refresh],
  );

  // What live trials need: the credentials, and a way to the state their `done` brings.
  const creds = phase.kind === "ready" ? credsRef.current : null;
  const live = useMemo<LiveSession | null>(
    () =>
      creds
        ? {
            creds,
            advance: (next: SessionState) => {
              if (alive.current) setPhase({ kind: "ready", state: next });
            },
            refresh: () => {
              refresh(creds).catch((error: unknown) => {
                if (alive.current) setPhase({ kind: "stopped", stop: stopFromError(error) });
              });
            },
            unauthorized: (message: string) => {
              if (alive.current)
                setPhase({
                  kind: "stopped",
                  stop: { code: "unauthorized", title: "Your session could not be verified", message, errors: [], canReload: true },
                });
            },
          }
        : null,
    [creds, refresh],
  );

  const bannerView = banner ? <NetworkBanner deadline={banner.deadline} onRetryNow={() => sleeper.wakeNow()} /> : null;

  if (phase.kind === "loading") {
    return (
      <>
        <h1 className="sr-only">Loading the study</h1>
        {bannerView}
        <p className="loading" role="status" data-testid="loading">
          Loading the study…
        </p>
      </>
    );
  }
  if (phase.kind === "stopped") {
    return <StopMessage stop={phase.stop} />;
  }

  const { state } = phase;
  const ended = state.status !== "active" || state.trial === null;
  const trial = state.trial;
  return (
    <>
      <p className="experiment-name" data-testid="experiment-name">
        {state.experiment.name}
      </p>
      {bannerView}
      <ProgressBar index={ended ? state.trial_count : state.trial_index} count={state.trial_count} />
      {ended || trial === null ? (
        <Completion state={state} />
      ) : (
        <InputGate slug={slug} required={state.experiment.required_input} firstPage={state.trial_index === 0} detect={detectTouchOnly}>
          <StudyNameContext.Provider value={state.experiment.name}>
            <LiveSessionContext.Provider value={live}>
              <TrialView
                key={`${trial.trial_index}:${trial.trial_id}`}
                trial={trial}
                filesBase={state.experiment.files_base}
                busy={busy}
                rejection={
                  rejection && rejection.trialIndex === trial.trial_index ? { message: rejection.message, errors: rejection.errors } : null
                }
                onSubmit={submit}
              />
            </LiveSessionContext.Provider>
          </StudyNameContext.Provider>
        </InputGate>
      )}
    </>
  );
}
