import { useEffect, useState } from "react";
import type { LiveStatus } from "./socket";

/** Close codes after which the server's last error message says why (a refused message, a flood). */
const REFUSED = new Set([1009, 4400, 4429]);

/** What a participant can do when the page cannot go on by itself. */
const WHAT_TO_DO = "Reload the page to try again; if it keeps happening, contact the researcher and tell them what this message says.";

/** What the connection's status means for the participant, and what they can do about it (nothing while it runs). */
export function StatusBanner({
  status,
  serverError,
  onReconnect,
  onContinue,
}: {
  status: LiveStatus;
  serverError: string | null;
  onReconnect: () => void;
  onContinue: () => void;
}) {
  const [now, setNow] = useState(() => Date.now());
  const retryAt = status.kind === "reconnecting" ? status.retryAt : null;
  useEffect(() => {
    if (retryAt === null) return;
    const timer = setInterval(() => setNow(Date.now()), 250);
    return () => clearInterval(timer);
  }, [retryAt]);

  if (status.kind === "reconnecting" || (status.kind === "connecting" && status.attempt > 0)) {
    const seconds = retryAt === null ? 0 : Math.max(0, Math.ceil((retryAt - now) / 1000));
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-reconnecting">
        <p className="banner-text">
          <strong>Connection to the robot lost — reconnecting…</strong> The robot waits where it is; you continue where you left off.{" "}
          <span>{retryAt === null || seconds === 0 ? "Trying now." : `Next try in ${seconds} s.`}</span>
          {serverError && status.kind === "reconnecting" && REFUSED.has(status.code) ? (
            <span className="live-server-error"> (The server said: {serverError})</span>
          ) : null}
        </p>
        <button type="button" className="btn btn-secondary" onClick={onReconnect} disabled={retryAt === null}>
          Reconnect now
        </button>
      </div>
    );
  }
  if (status.kind === "failed") {
    // trial_failed: the server stored the trial as failed and the session moved on.
    const movedOn = status.code === "trial_failed";
    const trial = status.trial ? ` (part ${status.trial.index + 1}, ${status.trial.stimulus_type}, id ${status.trial.id})` : "";
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-failed" data-code={status.code}>
        <p className="banner-text">
          <strong>This part of the study stopped because of a problem on our side.</strong>{" "}
          {movedOn ? "What you did so far is saved; you can go on with the next part." : WHAT_TO_DO}
        </p>
        <p className="banner-text live-server-error" data-testid="live-failed-message">
          The server said{trial}: {status.message || status.code}
        </p>
        {movedOn ? (
          <button type="button" className="btn btn-primary" data-testid="live-continue" onClick={onContinue}>
            Continue
          </button>
        ) : (
          <>
            <button type="button" className="btn btn-secondary" data-testid="live-try-again" onClick={onReconnect}>
              Try again
            </button>{" "}
            <button type="button" className="btn btn-secondary" onClick={() => window.location.reload()}>
              Reload the page
            </button>
          </>
        )}
      </div>
    );
  }
  if (status.kind === "gave_up") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-gave-up">
        <p className="banner-text">
          <strong>The connection to the robot could not be restored</strong> after {status.tries} tries. Check your internet connection.{" "}
          {WHAT_TO_DO}
          {status.message ? <span className="live-server-error"> (The server said: {status.message})</span> : null}
        </p>
        <button type="button" className="btn btn-secondary" data-testid="live-try-again" onClick={onReconnect}>
          Try again
        </button>{" "}
        <button type="button" className="btn btn-secondary" onClick={() => window.location.reload()}>
          Reload the page
        </button>
      </div>
    );
  }
  if (status.kind === "replaced") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-replaced">
        <p className="banner-text">
          <strong>This part of the study is open in another window or tab.</strong> Continue there, or close the other window and take it
          back here.
        </p>
        <button type="button" className="btn btn-secondary" data-testid="live-take-over" onClick={onReconnect}>
          Continue here
        </button>
      </div>
    );
  }
  if (status.kind === "not_current") {
    return (
      <div className="notice-box" role="status" data-testid="live-not-current">
        <p>This part of the study is already over; loading the next part…</p>
      </div>
    );
  }
  if (status.kind === "unauthorized") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-unauthorized">
        <p className="banner-text">{serverError ?? "Your session could not be verified."}</p>
      </div>
    );
  }
  return null;
}
