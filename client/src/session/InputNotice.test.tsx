// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it } from "vitest";
import { fakeApi, state, trial } from "../test/fakeApi";
import { makeSpec } from "../test/specs";
import { deviceList, isTouchOnly } from "./InputNotice";
import { SessionRunner } from "./SessionRunner";

const first = trial(0, makeSpec("text-display", { text: "<p>Welcome</p>" }));
const later = trial(4, makeSpec("text-display", { text: "<p>Welcome back</p>" }));
const needs = (required_input: string[], t = first) =>
  state(t, {
    experiment: {
      slug: "demo",
      name: "Demo study",
      files_base: "/files/demo/",
      required_input: required_input as ("keyboard" | "gamepad")[],
    },
  });

beforeEach(() => sessionStorage.clear());
afterEach(cleanup);

describe("the required-input notice", () => {
  it("warns a touch-only device before the first trial, and lets the participant go on", async () => {
    const { api } = fakeApi({ get: async () => needs(["keyboard"]) });
    render(<SessionRunner slug="demo" search="" api={api} detectTouchOnly={() => true} />);
    const notice = await screen.findByTestId("input-notice");
    expect(notice.querySelector("h1")?.textContent).toBe("This study needs a keyboard");
    expect(screen.queryByTestId("continue")).toBeNull();
    fireEvent.click(screen.getByTestId("input-notice-continue"));
    expect(screen.queryByTestId("input-notice")).toBeNull();
    expect(screen.getByTestId("continue")).toBeTruthy();
    // Chosen once for the session: a reload does not ask again.
    cleanup();
    render(<SessionRunner slug="demo" search="" api={api} detectTouchOnly={() => true} />);
    await screen.findByTestId("continue");
    expect(screen.queryByTestId("input-notice")).toBeNull();
  });

  it("goes away when a gamepad connects, for a study a gamepad can do", async () => {
    const { api } = fakeApi({ get: async () => needs(["sipAndPuff"]) });
    render(<SessionRunner slug="demo" search="" api={api} detectTouchOnly={() => true} />);
    expect((await screen.findByTestId("input-notice")).textContent).toContain("press one of its buttons");
    act(() => void window.dispatchEvent(new Event("gamepadconnected")));
    expect(screen.queryByTestId("input-notice")).toBeNull();
  });

  it("says nothing on a computer, to a study without devices, or to a resumed session", async () => {
    for (const [s, touch] of [
      [needs(["keyboard"]), false],
      [needs([]), true],
      [needs(["keyboard"], later), true],
    ] as const) {
      const { api } = fakeApi({ get: async () => s });
      render(<SessionRunner slug="demo" search="" api={api} detectTouchOnly={() => touch} />);
      await screen.findByTestId("continue");
      expect(screen.queryByTestId("input-notice")).toBeNull();
      cleanup();
    }
  });

  it("reads touch-only from the pointer media queries and touch points", () => {
    const media = (matches: string[]) => (q: string) => matches.includes(q);
    expect(isTouchOnly(media(["(any-pointer: coarse)"]), { maxTouchPoints: 5 })).toBe(true);
    expect(isTouchOnly(media(["(any-pointer: coarse)", "(any-pointer: fine)"]), { maxTouchPoints: 10 })).toBe(false);
    expect(isTouchOnly(media(["(any-hover: hover)"]), { maxTouchPoints: 0 })).toBe(false);
    expect(isTouchOnly(media([]), { maxTouchPoints: 0 })).toBe(false);
    expect(deviceList(["keyboard", "gamepad", "sipAndPuff"])).toBe("a keyboard, a gamepad or joystick or a sip-and-puff");
  });
});
