import type { ErrorDetail, ErrorItem } from "./types";

/** The server answered with an error status. `detail` is normalised to the contract's shape. */
export class ApiError extends Error {
  readonly status: number;
  readonly detail: ErrorDetail;

  constructor(status: number, detail: ErrorDetail) {
    super(detail.message);
    this.name = "ApiError";
    this.status = status;
    this.detail = detail;
  }

  get code(): string {
    return this.detail.code;
  }
}

/** The request never got an answer (offline, DNS, connection reset, timeout). */
export class NetworkError extends Error {
  constructor(message: string) {
    super(message);
    this.name = "NetworkError";
  }
}

/** Worth retrying on its own: no answer at all, or a server-side failure. */
export function isRetryable(error: unknown): boolean {
  if (error instanceof NetworkError) return true;
  if (error instanceof ApiError) return error.status >= 500 || error.status === 408 || error.status === 429;
  return false;
}

function isRecord(value: unknown): value is Record<string, unknown> {
  return typeof value === "object" && value !== null && !Array.isArray(value);
}

function statusCode(status: number): string {
  if (status === 401) return "unauthorized";
  if (status === 404) return "not_found";
  if (status === 422) return "invalid_request";
  return status >= 500 ? "server_error" : "http_error";
}

/**
 * Turns whatever an error response carried into `{code, message, errors}`.
 * The contract's shape is `{"detail": {...}}`; FastAPI's own `{"detail": "text"}` and
 * request-validation `{"detail": [{loc, msg}]}` bodies are understood too.
 */
export function normaliseErrorBody(status: number, body: unknown, statusText = ""): ErrorDetail {
  const fallback = statusText ? `${status} ${statusText}` : `The server answered with status ${status}.`;
  const detail = isRecord(body) ? body["detail"] : undefined;
  if (isRecord(detail)) {
    const errors: ErrorItem[] = Array.isArray(detail["errors"])
      ? detail["errors"].filter(isRecord).map((e) => ({
          path: typeof e["path"] === "string" ? e["path"] : "",
          message: typeof e["message"] === "string" ? e["message"] : "",
        }))
      : [];
    return {
      code: typeof detail["code"] === "string" ? detail["code"] : statusCode(status),
      message: typeof detail["message"] === "string" && detail["message"] ? detail["message"] : fallback,
      errors,
    };
  }
  if (typeof detail === "string") {
    return { code: statusCode(status), message: detail, errors: [] };
  }
  if (Array.isArray(detail)) {
    const errors: ErrorItem[] = detail.filter(isRecord).map((e) => ({
      path: Array.isArray(e["loc"]) ? e["loc"].map(String).join(".") : "",
      message: typeof e["msg"] === "string" ? e["msg"] : "",
    }));
    return { code: statusCode(status), message: "The request was not accepted.", errors };
  }
  return { code: statusCode(status), message: fallback, errors: [] };
}
