import { useEffect, useState } from "react";
import { secondsLeft } from "../lib/backoff";

interface NetworkBannerProps {
  /** Date.now() of the next automatic retry, or null while a retry is running. */
  deadline: number | null;
  onRetryNow: () => void;
}

/** Shown whenever a request got no answer (or a server failure) and is being retried. */
export function NetworkBanner({ deadline, onRetryNow }: NetworkBannerProps) {
  const [now, setNow] = useState(() => Date.now());
  useEffect(() => {
    if (deadline === null) return;
    setNow(Date.now());
    const timer = setInterval(() => setNow(Date.now()), 250);
    return () => clearInterval(timer);
  }, [deadline]);

  const status = deadline === null ? "Retrying now…" : `Retrying in ${secondsLeft(deadline, now)} s…`;
  return (
    <div className="banner banner-error" role="alert" data-testid="network-error">
      <p className="banner-text">
        <strong>Connection problem — your answers are kept.</strong> <span data-testid="retry-status">{status}</span>
      </p>
      <button type="button" className="btn btn-secondary" data-testid="retry-now" onClick={onRetryNow} disabled={deadline === null}>
        Retry now
      </button>
    </div>
  );
}
