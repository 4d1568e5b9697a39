import { describe, expect, it } from "vitest";
import { matchRoute } from "./router";

describe("matchRoute", () => {
  it("maps the start page, an experiment's link and its RemoteHRI prefix", () => {
    expect(matchRoute("/")).toEqual({ name: "home" });
    expect(matchRoute("/e/demo")).toEqual({ name: "experiment", slug: "demo" });
    expect(matchRoute("/e/demo/")).toEqual({ name: "experiment", slug: "demo" });
    expect(matchRoute("/x/demo/")).toEqual({ name: "experiment", slug: "demo" });
    expect(matchRoute("/x/demo")).toEqual({ name: "experiment", slug: "demo" });
  });

  it("finds no page elsewhere", () => {
    expect(matchRoute("/x/demo/getNextStimulus")).toEqual({ name: "not-found" });
    expect(matchRoute("/y/demo")).toEqual({ name: "not-found" });
    expect(matchRoute("/e/%E0%A4%A")).toEqual({ name: "not-found" });
  });
});
