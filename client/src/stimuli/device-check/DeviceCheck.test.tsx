// @vitest-environment jsdom
import { act, cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type { JsonValue, Trial } from "../../api/types";
import { buttonsDown, fakePads, FAKE_PAD_ID, type FakePads } from "../../input/fakePad";
import { pageTracker } from "../../input/gamepad";
import { manualFrames } from "../../test/manualFrames";
import { makeSpec } from "../../test/specs";
import { DeviceCheck } from "./DeviceCheck";

const THRESHOLDS = { puff: { soft: 0.1, softLimit: 0.4, hard: 0.6 }, sip: { soft: 0.1, softLimit: 0.4, hard: 0.6 }, release: 0.05 };
const PRESSURE = {
  device: "gamepad-pressure",
  axis: 1,
  invert: false,
  thresholds: THRESHOLDS,
  useDeviceCheck: true,
  showSignal: false,
} as const;

let pads: FakePads;
let frames: ReturnType<typeof manualFrames>;

beforeEach(() => {
  pads = fakePads();
  Object.defineProperty(navigator, "getGamepads", { value: pads.source, configurable: true });
  frames = manualFrames();
  vi.stubGlobal("requestAnimationFrame", (cb: FrameRequestCallback) => frames.request(() => cb(0)));
  vi.stubGlobal("cancelAnimationFrame", (h: number) => frames.cancel(h));
  pageTracker().reset();
});
afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

function setup(keys: Partial<Parameters<typeof makeSpec<"device-check">>[1]> = {}) {
  const spec = makeSpec("device-check", { input: PRESSURE, ...keys });
  const trial = {
    trial_index: 0,
    trial_id: "blocks[0].trials[0]",
    trial_type: "device-check",
    block_name: null,
    active: false,
    spec,
  } as Trial;
  const submit = vi.fn<(response: JsonValue) => void>();
  render(<DeviceCheck trial={trial} spec={spec} filesBase="/files/x/" submit={submit} busy={false} rejection={null} />);
  const frame = (n = 1) => {
    for (let i = 0; i < n; i += 1) act(() => frames.run());
  };
  return { submit, frame };
}

const signal = () => screen.getByTestId("device-signal");
const continueButton = () => screen.getByTestId("continue");

describe("DeviceCheck", () => {
  it("waits for the pad, then shows its pressure read with the thresholds the participant sets", () => {
    const { submit, frame } = setup();
    frame();
    expect(signal().dataset.state).toBe("waiting");
    expect(continueButton()).toHaveProperty("disabled", true);
    pads.connect({ buttons: buttonsDown(16, 0), axes: [0, 0.01, 0, 0] });
    frame();
    expect(screen.getByTestId("device-check-found").textContent).toContain(FAKE_PAD_ID);
    pads.update(0, { buttons: buttonsDown(16) });
    frame(10); // at rest: the offset (0.01) is taken
    pads.update(0, { axes: [0, 0.46, 0, 0] });
    frame();
    expect(signal().dataset.classified).toBe("soft_puff"); // the hysteresis band, coming from neutral
    fireEvent.change(screen.getByTestId("threshold-puff-softLimit"), { target: { value: "0.3" } });
    fireEvent.change(screen.getByTestId("threshold-puff-hard"), { target: { value: "0.4" } });
    pads.update(0, { axes: [0, 0.47, 0, 0] });
    frame();
    expect(signal().dataset.classified).toBe("hard_puff");
    expect(screen.getByTestId("device-check-peaks").textContent).toContain("puff 0.46");
    pads.update(0, { axes: [0, 0.01, 0, 0] });
    frame();
    fireEvent.click(continueButton());
    expect(submit).toHaveBeenCalledTimes(1);
    const response = submit.mock.calls[0]?.[0] as Record<string, JsonValue>;
    expect(response).toMatchObject({
      detected: true,
      gamepad: { id: FAKE_PAD_ID, mapping: "standard", axes: 4, buttons: 16 },
      settings: { thresholds: { ...THRESHOLDS, puff: { soft: 0.1, softLimit: 0.3, hard: 0.4 } }, axis: 1, invert: false },
    });
    expect((response.restOffset as number[])[1]).toBeCloseTo(0.01);
    expect(response.samples).toBeGreaterThan(10);
  });

  it("refuses settings the server would refuse, naming the field", () => {
    const { frame } = setup();
    pads.connect({ buttons: buttonsDown(16, 0) });
    frame(3);
    fireEvent.change(screen.getByTestId("threshold-sip-hard"), { target: { value: "0.2" } });
    expect(screen.getByRole("alert").textContent).toMatch(/sip: hard must be at least the soft limit \(0\.4\)/);
    expect(screen.getByTestId("threshold-sip-hard").getAttribute("aria-invalid")).toBe("true");
    expect(continueButton()).toHaveProperty("disabled", true);
    fireEvent.click(screen.getByTestId("device-check-reset"));
    expect(continueButton()).toHaveProperty("disabled", false);
  });

  it("without requireDevice the participant may go on with the keyboard, sending no settings", () => {
    const { submit, frame } = setup({ requireDevice: false });
    frame();
    expect(continueButton().textContent).toBe("Continue with the keyboard");
    fireEvent.click(continueButton());
    expect(submit.mock.calls[0]?.[0]).toEqual({ detected: false, gamepad: null, settings: {}, restOffset: [], samples: 0 });
  });

  it("a check that is not adjustable has no form and sends no settings", () => {
    const { submit, frame } = setup({ adjustable: false });
    pads.connect({ buttons: buttonsDown(16, 0) });
    frame(3);
    expect(screen.queryByTestId("device-check-settings")).toBeNull();
    fireEvent.click(continueButton());
    const response = submit.mock.calls[0]?.[0] as Record<string, JsonValue> | undefined;
    expect(response?.settings).toEqual({});
  });
});
