// @vitest-environment jsdom
import { cleanup, render, screen, waitFor } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import type { Api } from "../api/client";
import type { ExperimentSummary } from "../api/types";
import { ExperimentPicker } from "./ExperimentPicker";

function apiListing(list: ExperimentSummary[]): Api {
  const fail = () => Promise.reject(new Error("not used"));
  return { listExperiments: async () => list, startSession: fail, getSession: fail, postResult: fail };
}

afterEach(() => {
  cleanup();
  window.history.replaceState(null, "", "/");
});

describe("ExperimentPicker", () => {
  it("runs the only experiment, keeping the query string", async () => {
    window.history.replaceState(null, "", "/?PROLIFIC_PID=p1");
    render(<ExperimentPicker search="?PROLIFIC_PID=p1" api={apiListing([{ slug: "demo", name: "Demo", version: "1" }])} />);
    await waitFor(() => expect(window.location.pathname).toBe("/e/demo"));
    expect(window.location.search).toBe("?PROLIFIC_PID=p1");
  });

  it("lists several experiments with links that keep the query string", async () => {
    const list = [
      { slug: "a", name: "Study A", version: "1" },
      { slug: "b c", name: "Study B", version: "1" },
    ];
    render(<ExperimentPicker search="?x=1" api={apiListing(list)} />);
    const b = await screen.findByTestId("experiment-b c");
    expect(b.getAttribute("href")).toBe("/e/b%20c?x=1");
    expect(screen.getByTestId("experiment-a").textContent).toBe("Study A");
    expect(window.location.pathname).toBe("/");
  });
});
