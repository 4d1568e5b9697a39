import { describe, expect, it } from "vitest";
import { ApiError, isRetryable, NetworkError, normaliseErrorBody } from "./errors";

describe("normaliseErrorBody", () => {
  it("reads the contract's error body", () => {
    const d = normaliseErrorBody(422, {
      detail: {
        code: "invalid_response",
        message: "Some answers are missing.",
        errors: [{ path: "response.answers.q3", message: "required" }],
      },
    });
    expect(d).toEqual({
      code: "invalid_response",
      message: "Some answers are missing.",
      errors: [{ path: "response.answers.q3", message: "required" }],
    });
  });
  it("understands FastAPI's own bodies", () => {
    expect(normaliseErrorBody(404, { detail: "Not Found" })).toEqual({ code: "not_found", message: "Not Found", errors: [] });
    const v = normaliseErrorBody(422, { detail: [{ loc: ["body", "trial_index"], msg: "Field required" }] });
    expect(v.errors).toEqual([{ path: "body.trial_index", message: "Field required" }]);
    expect(normaliseErrorBody(502, null, "Bad Gateway").message).toBe("502 Bad Gateway");
  });
});

describe("isRetryable", () => {
  it("retries network failures and 5xx, not 4xx", () => {
    const detail = { code: "x", message: "x", errors: [] };
    expect(isRetryable(new NetworkError("offline"))).toBe(true);
    expect(isRetryable(new ApiError(503, detail))).toBe(true);
    expect(isRetryable(new ApiError(422, detail))).toBe(false);
    expect(isRetryable(new ApiError(409, detail))).toBe(false);
    expect(isRetryable(new Error("bug"))).toBe(false);
  });
});
