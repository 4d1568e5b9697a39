import type { ErrorItem } from "../api/types";

export interface Stop {
  code: string;
  title: string;
  message: string;
  errors: ErrorItem[];
  canReload: boolean;
}

/** A session that cannot go on (already took part, restart blocked, not found, refused…). */
export function StopMessage({ stop }: { stop: Stop }) {
  return (
    <section className="stop" role="alert" data-testid="session-error" data-code={stop.code}>
      <h1>{stop.title}</h1>
      <p className="stop-message" data-testid="session-error-message">
        {stop.message}
      </p>
      {stop.errors.length > 0 ? (
        <ul className="error-list">
          {stop.errors.map((e, i) => (
            <li key={`${e.path}-${i}`}>
              {e.path ? <code>{e.path}</code> : null}
              {e.path && e.message ? ": " : null}
              {e.message}
            </li>
          ))}
        </ul>
      ) : null}
      {stop.canReload ? (
        <button type="button" className="btn btn-secondary" onClick={() => window.location.reload()}>
          Reload the page
        </button>
      ) : null}
    </section>
  );
}
