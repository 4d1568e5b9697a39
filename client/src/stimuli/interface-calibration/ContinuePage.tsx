import { useCallback, useId, useLayoutEffect, useRef, type ReactNode } from "react";
import type { DeviceAnswers } from "./deviceAnswers";
import { useAnswerWindow } from "./useAnswerWindow";
import { useArmed } from "./useArmed";
import { useRunKeys } from "./useRunKeys";

interface ContinuePageProps {
  /** For `data-testid`: `calibration-<kind>`, its button `calibration-<kind>-continue`. */
  kind: string;
  title: string;
  buttonLabel: string;
  /** The device window's token: unique per page shown. */
  token: string;
  answers: DeviceAnswers | null;
  /** The device's keys (key -> action) and actions: any of them continues too. */
  keys: Readonly<Record<string, string>>;
  choices: readonly string[];
  onContinue: () => void;
  children?: ReactNode;
}

/**
 * A page between runs (the mapping, a refresher, the retry notice) that the participant
 * leaves when ready: with its button (focused, for Enter/Space and switch access), a key of
 * the device, or a device action. It waits CONTINUE_ARM_MS first, so an answer meant for the
 * last prompt does not skip it.
 */
export function ContinuePage({ kind, title, buttonLabel, token, answers, keys, choices, onContinue, children }: ContinuePageProps) {
  const armed = useArmed(true);
  const bodyId = useId();
  const titleId = useId();
  const buttonRef = useRef<HTMLButtonElement | null>(null);
  const go = useCallback(() => {
    if (armed) onContinue();
  }, [armed, onContinue]);

  useLayoutEffect(() => buttonRef.current?.focus({ preventScroll: true }), []);
  useRunKeys(keys, choices, go, { preventScroll: false });
  useAnswerWindow(answers, armed ? token : null, go);

  return (
    <section className={`calibration-page calibration-${kind}`} data-testid={`calibration-${kind}`} aria-labelledby={titleId}>
      <h2 id={titleId} className="calibration-page-title">
        {title}
      </h2>
      <div id={bodyId} className="calibration-page-body">
        {children}
      </div>
      <p className="calibration-page-hint">
        {answers !== null
          ? "Continue when you are ready: the button, any input of your device, or one of its keys."
          : "Continue when you are ready: the button, or one of the device's keys."}
      </p>
      <button
        ref={buttonRef}
        type="button"
        className="btn btn-primary calibration-continue"
        data-testid={`calibration-${kind}-continue`}
        aria-describedby={bodyId}
        aria-disabled={!armed || undefined}
        onClick={go}
      >
        {buttonLabel}
      </button>
    </section>
  );
}
