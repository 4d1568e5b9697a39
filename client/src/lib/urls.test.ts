import { describe, expect, it } from "vitest";
import { queryParams, resolveMediaUrl, safeRedirect } from "./urls";

describe("resolveMediaUrl", () => {
  const base = "/files/demo/";
  it("puts relative paths under the experiment folder", () => {
    expect(resolveMediaUrl("media/robot.png", base)).toBe("/files/demo/media/robot.png");
    expect(resolveMediaUrl("./tone.wav", base)).toBe("/files/demo/tone.wav");
    expect(resolveMediaUrl("a b.png", "/files/demo")).toBe("/files/demo/a b.png");
  });
  it("leaves absolute, root-relative and data addresses alone", () => {
    for (const src of [
      "https://example.org/v.mp4",
      "//cdn.example.org/x.png",
      "/static/x.png",
      "data:image/png;base64,AAAA",
      "blob:abc",
      "#top",
    ]) {
      expect(resolveMediaUrl(src, base)).toBe(src);
    }
  });
  it("keeps an empty address empty", () => {
    expect(resolveMediaUrl("  ", base)).toBe("");
  });
});

describe("queryParams", () => {
  it("takes every query parameter", () => {
    expect(queryParams("?PROLIFIC_PID=abc&STUDY_ID=s%201&x=")).toEqual({ PROLIFIC_PID: "abc", STUDY_ID: "s 1", x: "" });
    expect(queryParams("")).toEqual({});
  });
});

describe("safeRedirect", () => {
  it("follows only http(s)", () => {
    expect(safeRedirect("https://app.prolific.com/submissions/complete?cc=X", "http://localhost")).toBe(
      "https://app.prolific.com/submissions/complete?cc=X",
    );
    expect(safeRedirect("javascript:alert(1)", "http://localhost")).toBeNull();
    expect(safeRedirect(null, "http://localhost")).toBeNull();
    expect(safeRedirect("/done", "http://localhost:8011")).toBe("http://localhost:8011/done");
  });
});
