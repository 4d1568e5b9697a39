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
    render(
      <ExperimentPicker
        search="?PROLIFIC_PID=p1"
        api={apiListing([{ slug: "demo", name: "Demo", version: "1", allow_anonymous: false }])}
      />,
    );
    await waitFor(() => expect(window.location.pathname).toBe("/e/demo"));
    expect(window.location.search).toBe("?PROLIFIC_PID=p1");
  });

  it("lists several experiments with links that keep the query string", async () => {
    const list = [
      { slug: "a", name: "Study A", version: "1", allow_anonymous: false },
      { slug: "b c", name: "Study B", version: "1", allow_anonymous: false },
    ];
    render(<ExperimentPicker search="?x=1&workerId=w1" api={apiListing(list)} />);
    const b = await screen.findByTestId("experiment-b c");
    expect(b.getAttribute("href")).toBe("/e/b%20c?x=1&workerId=w1");
    expect(screen.getByTestId("experiment-a").textContent).toBe("Study A");
    expect(window.location.pathname).toBe("/");
  });

  it("starts nothing for a visitor without a participant id unless an experiment allows it", async () => {
    const list = [
      { slug: "a", name: "Study A", version: "1", allow_anonymous: false },
      { slug: "b", name: "Study B", version: "1", allow_anonymous: false },
    ];
    let starts = 0;
    const api = {
      ...apiListing(list),
      startSession: () => {
        starts += 1;
        return Promise.reject(new Error("started"));
      },
    };
    for (const search of ["", "?PROLIFIC_PID=", "?STUDY_ID=s1"]) {
      render(<ExperimentPicker search={search} api={api} />);
      const page = await screen.findByTestId("invitation-needed");
      expect(page.textContent).toContain("open the link from your study invitation");
      expect(screen.queryByTestId("experiment-a")).toBeNull();
      expect(window.location.pathname).toBe("/");
      cleanup();
    }
    render(<ExperimentPicker search="" api={apiListing(list.slice(0, 1))} />);
    await screen.findByTestId("invitation-needed");
    expect(window.location.pathname).toBe("/");
    expect(starts).toBe(0);
  });

  it("offers a visitor without an id only the experiments that allow it", async () => {
    const list = [
      { slug: "a", name: "Study A", version: "1", allow_anonymous: false },
      { slug: "demo", name: "Demo", version: "1", allow_anonymous: true },
    ];
    render(<ExperimentPicker search="" api={apiListing(list)} />);
    await waitFor(() => expect(window.location.pathname).toBe("/e/demo"));
  });

  it("lists only the experiments that allow it when several do", async () => {
    const list = [
      { slug: "a", name: "Study A", version: "1", allow_anonymous: true },
      { slug: "b", name: "Study B", version: "1", allow_anonymous: false },
      { slug: "c", name: "Study C", version: "1", allow_anonymous: true },
    ];
    render(<ExperimentPicker search="" api={apiListing(list)} />);
    await screen.findByTestId("experiment-a");
    expect(screen.getByTestId("experiment-c")).toBeTruthy();
    expect(screen.queryByTestId("experiment-b")).toBeNull();
  });

  it("still says no study is open when there is none", async () => {
    render(<ExperimentPicker search="" api={apiListing([])} />);
    expect((await screen.findByTestId("experiment-list")).textContent).toContain("No study is open");
  });
});
