// @vitest-environment jsdom
import { describe, expect, it } from "vitest";
import { sanitizeHtml } from "./sanitize";

describe("sanitizeHtml", () => {
  it("removes scripts and event handlers", () => {
    const out = sanitizeHtml('<p onclick="steal()">Hi<script>alert(1)</script></p><a href="javascript:alert(1)">x</a>', "/files/demo/");
    expect(out).not.toMatch(/script|onclick|javascript:/);
    expect(out).toContain("<p>Hi</p>");
  });

  it("resolves relative img src against files_base, leaves absolute ones", () => {
    const out = sanitizeHtml('<img src="media/robot.png" alt="r"><img src="https://example.org/a.png">', "/files/demo/");
    expect(out).toContain('src="/files/demo/media/robot.png"');
    expect(out).toContain('src="https://example.org/a.png"');
  });

  it("uses the folder of each call", () => {
    expect(sanitizeHtml('<img src="a.png">', "/files/one/")).toContain("/files/one/a.png");
    expect(sanitizeHtml('<img src="a.png">', "/files/two/")).toContain("/files/two/a.png");
  });

  it("opens links beside the study", () => {
    const out = sanitizeHtml('<a href="info.pdf">info</a>', "/files/demo/");
    expect(out).toContain('target="_blank"');
    expect(out).toContain('rel="noopener noreferrer"');
  });
});
