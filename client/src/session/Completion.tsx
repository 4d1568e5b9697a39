import { useEffect, useState } from "react";
import type { SessionState } from "../api/types";
import { SafeHtml } from "../components/SafeHtml";
import { safeRedirect } from "../lib/urls";

export const REDIRECT_DELAY_MS = 3_000;

interface CompletionProps {
  state: SessionState;
  /** Replaced in tests; follows the redirect. */
  navigate?: (url: string) => void;
}

function CopyButton({ text }: { text: string }) {
  const [copied, setCopied] = useState(false);
  if (typeof navigator === "undefined" || !navigator.clipboard) return null;
  return (
    <button
      type="button"
      className="btn btn-secondary btn-small"
      onClick={() => {
        navigator.clipboard.writeText(text).then(
          () => setCopied(true),
          () => setCopied(false),
        );
      }}
    >
      {copied ? "Copied" : "Copy code"}
    </button>
  );
}

/** The end of a session (completed or declined): message, completion code, redirect. */
export function Completion({ state, navigate = (url) => window.location.assign(url) }: CompletionProps) {
  const completion = state.completion;
  const redirect = safeRedirect(completion?.redirect_url, window.location.origin);
  const [deadline] = useState(() => Date.now() + REDIRECT_DELAY_MS);
  const [left, setLeft] = useState(Math.ceil(REDIRECT_DELAY_MS / 1000));

  useEffect(() => {
    if (!redirect) return;
    const tick = setInterval(() => setLeft(Math.max(0, Math.ceil((deadline - Date.now()) / 1000))), 250);
    const go = setTimeout(() => navigate(redirect), Math.max(0, deadline - Date.now()));
    return () => {
      clearInterval(tick);
      clearTimeout(go);
    };
  }, [redirect, deadline, navigate]);

  const fallback =
    state.status === "declined"
      ? "You chose not to take part. Thank you for your time."
      : state.status === "abandoned"
        ? "This session has ended."
        : "Thank you for taking part. Your answers have been saved.";
  const heading = state.status === "declined" ? "You did not take part" : state.status === "abandoned" ? "Session ended" : "Thank you!";

  return (
    <section className="completion" data-testid="completion" data-status={state.status}>
      <h1 tabIndex={-1}>{heading}</h1>
      <div data-testid="completion-message">
        {completion?.message ? <SafeHtml html={completion.message} filesBase={state.experiment.files_base} /> : <p>{fallback}</p>}
      </div>
      {completion?.code ? (
        <div className="completion-code-box">
          <p>Your completion code:</p>
          <p className="completion-code-row">
            <strong className="completion-code" data-testid="completion-code">
              {completion.code}
            </strong>
            <CopyButton text={completion.code} />
          </p>
        </div>
      ) : null}
      {redirect ? (
        <p className="redirect" data-testid="redirect">
          You will be taken back automatically in {left} s.{" "}
          <a href={redirect} data-testid="redirect-link">
            Go now
          </a>
        </p>
      ) : null}
    </section>
  );
}
