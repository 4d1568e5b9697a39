// @vitest-environment jsdom
import { act, cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import { state } from "../test/fakeApi";
import { Completion } from "./Completion";

afterEach(() => {
  cleanup();
  vi.useRealTimers();
});

describe("Completion", () => {
  it("shows the code and redirects after 3 s, with a link to go now", () => {
    vi.useFakeTimers();
    const navigate = vi.fn();
    const done = state(null, {
      completion: { code: "ABC123", redirect_url: "https://example.org/done?cc=ABC123", message: "<p>Thanks!</p>" },
    });
    render(<Completion state={done} navigate={navigate} />);
    expect(screen.getByTestId("completion-code").textContent).toBe("ABC123");
    expect(screen.getByTestId("completion-message").textContent).toBe("Thanks!");
    expect(screen.getByTestId("redirect-link").getAttribute("href")).toBe("https://example.org/done?cc=ABC123");
    act(() => void vi.advanceTimersByTime(2900));
    expect(navigate).not.toHaveBeenCalled();
    act(() => void vi.advanceTimersByTime(200));
    expect(navigate).toHaveBeenCalledWith("https://example.org/done?cc=ABC123");
  });

  it("does not redirect without a redirect_url, nor to a non-http address", () => {
    vi.useFakeTimers();
    const navigate = vi.fn();
    render(
      <Completion
        state={state(null, { completion: { code: null, redirect_url: "javascript:alert(1)", message: "Bye" } })}
        navigate={navigate}
      />,
    );
    act(() => void vi.advanceTimersByTime(5000));
    expect(navigate).not.toHaveBeenCalled();
    expect(screen.queryByTestId("completion-code")).toBeNull();
    expect(screen.queryByTestId("redirect")).toBeNull();
  });
});
