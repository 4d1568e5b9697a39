import { useEffect, useMemo, useState } from "react";
import { createApi, type Api } from "../api/client";
import { isRetryable } from "../api/errors";
import type { ExperimentSummary } from "../api/types";
import { NetworkBanner } from "../components/NetworkBanner";
import { retryUntilAnswered, WakeableSleep } from "../lib/backoff";
import { experimentPath, navigate } from "../lib/router";
import { stopFromError } from "./flow";
import { StopMessage, type Stop } from "./StopMessage";

const defaultApi = createApi();

/** The URL parameters that name a participant (the server's `PARTICIPANT_ID_PARAMETERS`). */
export const PARTICIPANT_ID_PARAMETERS = ["PROLIFIC_PID", "workerId", "participantId"] as const;

/** Whether the link names a participant (a non-empty participant id parameter). */
export function namesParticipant(search: string): boolean {
  const params = new URLSearchParams(search);
  return PARTICIPANT_ID_PARAMETERS.some((key) => (params.get(key) ?? "") !== "");
}

/** `/`: runs the only experiment there is, or lists them. A visitor whose link names no
 * participant is offered only the experiments that allow it (`allowAnonymous`); with none,
 * they are asked to open the link from their invitation, and no session is started. */
export function ExperimentPicker({ search, api = defaultApi }: { search: string; api?: Api }) {
  const [list, setList] = useState<ExperimentSummary[] | null>(null);
  const [withoutId, setWithoutId] = useState(false);
  const [stop, setStop] = useState<Stop | null>(null);
  const [deadline, setDeadline] = useState<number | null | undefined>(undefined);
  const sleeper = useMemo(() => new WakeableSleep(), []);

  useEffect(() => {
    let alive = true;
    retryUntilAnswered(() => api.listExperiments(), {
      isRetryable,
      sleep: sleeper.sleep,
      cancelled: () => !alive,
      onWait: (w) => alive && setDeadline((d) => (w ? w.deadline : d === undefined ? undefined : null)),
    }).then(
      (experiments) => {
        if (!alive) return;
        setDeadline(undefined);
        const named = namesParticipant(search);
        const offered = named ? experiments : experiments.filter((e) => e.allow_anonymous);
        const only = offered.length === 1 ? offered[0] : undefined;
        setWithoutId(!named && experiments.length > 0);
        if (only) navigate(experimentPath(only.slug, search), true);
        else setList(offered);
      },
      (error: unknown) => {
        if (!alive) return;
        setDeadline(undefined);
        setStop(stopFromError(error));
      },
    );
    return () => {
      alive = false;
      sleeper.wakeNow();
    };
  }, [api, search, sleeper]);

  const banner = deadline !== undefined ? <NetworkBanner deadline={deadline} onRetryNow={() => sleeper.wakeNow()} /> : null;
  if (stop) return <StopMessage stop={stop} />;
  if (list === null) {
    return (
      <>
        <h1 className="sr-only">Loading the studies</h1>
        {banner}
        <p className="loading" role="status" data-testid="loading">
          Loading…
        </p>
      </>
    );
  }
  if (list.length === 0 && withoutId) {
    return (
      <section data-testid="invitation-needed">
        <h1>Please open the link from your study invitation</h1>
        <p>
          This page does not start a study by itself. To take part, open the link you were given in your study invitation (for example on
          Prolific or Mechanical Turk, or in the invitation email).
        </p>
      </section>
    );
  }
  if (list.length === 0) {
    return (
      <section data-testid="experiment-list">
        <h1>No study is open</h1>
        <p>There is no study to take part in at the moment.</p>
      </section>
    );
  }
  return (
    <section data-testid="experiment-list">
      <h1>Choose a study</h1>
      <ul className="experiment-list">
        {list.map((e) => (
          <li key={e.slug}>
            <a href={experimentPath(e.slug, search)} data-testid={`experiment-${e.slug}`}>
              {e.name}
            </a>
          </li>
        ))}
      </ul>
    </section>
  );
}
