import { useCallback, useLayoutEffect, useRef, useState } from "react";
import type { JsonValue, Trial } from "../api/types";
import { componentFor, stimulusTypeOf } from "../stimuli/registry";
import type { StimulusProps } from "../stimuli/types";
import { ErrorMessage } from "../components/ErrorMessage";

interface TrialViewProps {
  trial: Trial;
  filesBase: string;
  busy: boolean;
  rejection: StimulusProps["rejection"];
  /** `rtMs`: performance.now() from the trial's first render to the submit. */
  onSubmit: (trial: Trial, response: JsonValue, rtMs: number) => void;
}

/** The root of one trial: picks its stimulus component and measures the response time. Keyed by trial index. */
export function TrialView({ trial, filesBase, busy, rejection, onSubmit }: TrialViewProps) {
  const [shownAt] = useState(() => performance.now());
  const rootRef = useRef<HTMLElement | null>(null);
  const latest = useRef({ trial, onSubmit, busy });
  latest.current = { trial, onSubmit, busy };

  // A layout effect runs before the trial can be interacted with, so it never takes focus back
  // from a field the participant (or a validation message) already moved it to.
  useLayoutEffect(() => {
    // A new trial starts at the top, and screen readers move on with it.
    if (typeof window.scrollTo === "function") window.scrollTo({ top: 0 });
    rootRef.current?.focus({ preventScroll: true });
  }, []);

  const submit = useCallback(
    (response: JsonValue) => {
      const { trial: t, onSubmit: send, busy: isBusy } = latest.current;
      if (isBusy) return;
      send(t, response, Math.round(performance.now() - shownAt));
    },
    [shownAt],
  );

  const Stimulus = componentFor(trial);
  return (
    <section
      ref={rootRef}
      className="trial"
      tabIndex={-1}
      data-testid="trial"
      data-trial-index={trial.trial_index}
      data-trial-type={stimulusTypeOf(trial)}
      data-trial-id={trial.trial_id}
      aria-busy={busy || undefined}
    >
      <Stimulus trial={trial} spec={trial.spec} filesBase={filesBase} submit={submit} busy={busy} rejection={rejection} />
      {rejection ? <ErrorMessage message={rejection.message} errors={rejection.errors} /> : null}
    </section>
  );
}
