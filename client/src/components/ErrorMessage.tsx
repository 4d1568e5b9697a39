import type { ErrorItem } from "../api/types";

interface ErrorMessageProps {
  message: string;
  errors?: readonly ErrorItem[];
  testId?: string;
}

/** A message of the server (its `detail.message`, and `errors[].path` when given). */
export function ErrorMessage({ message, errors = [], testId = "submit-error" }: ErrorMessageProps) {
  return (
    <div className="error-box" role="alert" data-testid={testId}>
      <p className="error-title">{message}</p>
      {errors.length > 0 ? (
        <ul className="error-list">
          {errors.map((e, i) => (
            <li key={`${e.path}-${i}`}>
              {e.path ? <code>{e.path}</code> : null}
              {e.path && e.message ? ": " : null}
              {e.message}
            </li>
          ))}
        </ul>
      ) : null}
    </div>
  );
}
