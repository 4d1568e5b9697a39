// @vitest-environment jsdom
import { cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import { DeviceSignal, signed, STATUS_TEXT } from "./DeviceSignal";
import { buttonsDown } from "./fakePad";
import type { PadSnapshot, PadState } from "./gamepad";
import { DEFAULT_THRESHOLDS } from "./pressure";
import type { GamepadJoystick, GamepadPressure, SwitchButtons } from "./spec";

afterEach(cleanup);

const connected = (axes: number[], buttons: boolean[] = []): PadState => {
  const pad: PadSnapshot = { index: 0, id: "Pad", mapping: "standard", axes, buttons, timestamp: 0 };
  return { kind: "connected", pad };
};

const pressure: GamepadPressure = {
  device: "gamepad-pressure",
  axis: 1,
  invert: false,
  thresholds: { ...DEFAULT_THRESHOLDS, sip: { soft: 0.08, softLimit: 0.3, hard: 0.5 } },
};
const stick: GamepadJoystick = {
  device: "gamepad-joystick",
  axes: [0, 1],
  invert: [false, true],
  deadZone: 0.15,
  modeButtons: { mode_next: 0, mode_prev: 1 },
};
const head: SwitchButtons = {
  device: "buttons",
  interface: "head-array",
  map: { "button:0": "left", "button:1": "right", "button:2": "back" },
};

const signal = () => screen.getByTestId("device-signal");

describe("DeviceSignal without a pad", () => {
  it.each([
    [{ kind: "waiting" } as PadState, "Press a button on your device so the browser can see it"],
    [{ kind: "lost", id: "Pad" } as PadState, "Your device was disconnected \u2014 reconnect it and press a button"],
    [{ kind: "unsupported" } as PadState, STATUS_TEXT.unsupported],
  ])("tells the participant what to do (%o)", (state, text) => {
    render(<DeviceSignal spec={pressure} state={state} />);
    expect(signal().getAttribute("data-state")).toBe(state.kind);
    expect(screen.getByRole("status").textContent).toBe(text);
    expect(screen.queryByRole("img")).toBeNull();
  });
});

describe("DeviceSignal of a pressure sensor", () => {
  it("shows the pressure, its band edges and the classified action", () => {
    render(<DeviceSignal spec={pressure} state={connected([0.9, 0.5])} classified="hard_puff" />);
    const img = screen.getByRole("img");
    expect(img).toBe(signal());
    expect(img.getAttribute("aria-label")).toBe("Pressure +0.50 (puff): Hard puff");
    expect(img.getAttribute("data-state")).toBe("connected");
    expect(img.getAttribute("data-classified")).toBe("hard_puff");
    expect(screen.getByTestId("device-signal-action").textContent).toBe("Hard puff");
    const marker = screen.getByTestId("device-signal-marker");
    expect(marker.getAttribute("data-value")).toBe("0.5");
    expect(Number(marker.getAttribute("x"))).toBeCloseTo(150 - 2, 9); // 100 + 100 p, minus half its width
    const at = (edge: string) => img.querySelector(`[data-edge="${edge}"]`)?.getAttribute("data-at");
    expect([at("puff-soft"), at("puff-softLimit"), at("puff-hard")]).toEqual(["0.1", "0.4", "0.6"]);
    expect([at("sip-soft"), at("sip-softLimit"), at("sip-hard")]).toEqual(["-0.08", "-0.3", "-0.5"]);
    expect([at("sip-release"), at("puff-release")]).toEqual(["-0.05", "0.05"]);
    // The edges sit where the values are: x = 100 + 100 * value.
    expect(img.querySelector('[data-edge="sip-hard"]')?.getAttribute("x1")).toBe("50");
  });

  it("classifies the sample itself when not told, without hysteresis", () => {
    render(<DeviceSignal spec={pressure} state={connected([0, -0.2])} />);
    expect(signal().getAttribute("aria-label")).toBe("Pressure \u22120.20 (sip): Soft sip");
    expect(signal().getAttribute("data-classified")).toBe("soft_sip");
    cleanup();
    render(<DeviceSignal spec={pressure} state={connected([0, 0.5])} />);
    expect(signal().getAttribute("data-classified")).toBe("soft_puff"); // hysteresis band, from none
    cleanup();
    render(<DeviceSignal spec={{ ...pressure, invert: true }} state={connected([0, 0.7])} classified={null} />);
    expect(signal().getAttribute("aria-label")).toBe("Pressure \u22120.70 (sip): Hard sip");
    cleanup();
    render(<DeviceSignal spec={pressure} state={connected([0, 0])} />);
    expect(signal().getAttribute("aria-label")).toBe("Pressure 0.00: None");
  });

  it("says so when the pad has no such axis", () => {
    render(<DeviceSignal spec={pressure} state={connected([0.3])} />);
    expect(signal().getAttribute("aria-label")).toBe("No pressure: the device has no axis 1");
    expect(signal().getAttribute("data-classified")).toBe("none");
  });
});

describe("DeviceSignal of a joystick", () => {
  it("puts a dot at the stick, forward up, in a square with the dead-zone circle", () => {
    render(<DeviceSignal spec={stick} state={connected([0.3, -0.4], buttonsDown(4))} />);
    expect(signal().getAttribute("aria-label")).toBe("Stick x +0.30, y +0.40: moving");
    const dot = screen.getByTestId("device-signal-dot");
    expect([dot.getAttribute("cx"), dot.getAttribute("cy")]).toEqual(["0.3", "-0.4"]); // SVG y points down
    expect(screen.getByTestId("device-signal-deadzone").getAttribute("r")).toBe("0.15");
    expect(screen.queryByTestId("device-signal-twist")).toBeNull();
    expect(signal().getAttribute("data-classified")).toBe("none");
  });

  it("says centred within the dead zone, and lights the pressed mode button", () => {
    render(<DeviceSignal spec={stick} state={connected([0.06, 0.08], buttonsDown(4, 1))} />);
    expect(signal().getAttribute("aria-label")).toBe(
      "Stick x +0.06, y \u22120.08: centred (within the dead zone); button 2 (previous mode) pressed",
    );
    expect(signal().getAttribute("data-classified")).toBe("button:1");
    const pills = signal().querySelectorAll("li");
    expect([...pills].map((li) => [li.textContent, li.getAttribute("data-lit")])).toEqual([
      ["Button 1 \u00b7 Next mode", "false"],
      ["Button 2 \u00b7 Previous mode", "true"],
    ]);
  });

  it("shows the twist of a third axis as a bar", () => {
    render(<DeviceSignal spec={{ ...stick, axes: [0, 1, 3], invert: [false, true, false] }} state={connected([0, 0, 0, -0.5])} />);
    expect(screen.getByTestId("device-signal-twist").getAttribute("data-value")).toBe("-0.5");
    expect(signal().getAttribute("aria-label")).toBe("Stick x 0.00, y 0.00, twist \u22120.50: moving");
  });
});

describe("DeviceSignal of switches", () => {
  it("lights a pill per pressed mapped button, labelled with its action", () => {
    render(<DeviceSignal spec={head} state={connected([], buttonsDown(3, 2))} />);
    expect(signal().getAttribute("aria-label")).toBe("Switches: Back switch pressed");
    expect(signal().getAttribute("data-classified")).toBe("back");
    const pills = [...signal().querySelectorAll("li")];
    expect(pills.map((li) => li.textContent)).toEqual(["Left switch", "Right switch", "Back switch"]);
    expect(pills.map((li) => li.classList.contains("device-signal-pill-lit"))).toEqual([false, false, true]);
  });

  it("says none pressed, and shows a keyboard device's action", () => {
    render(<DeviceSignal spec={head} state={connected([], buttonsDown(3))} />);
    expect(signal().getAttribute("aria-label")).toBe("Switches: none pressed");
    cleanup();
    render(<DeviceSignal spec={{ device: "keys", interface: "sip-and-puff" }} state={{ kind: "waiting" }} classified="soft_puff" />);
    expect(screen.getByRole("img").getAttribute("aria-label")).toBe("Keyboard device: Soft puff");
  });
});

describe("signed", () => {
  it("formats with a sign and two decimals", () => {
    expect([signed(0.504), signed(-0.2), signed(0), signed(-0.001)]).toEqual(["+0.50", "\u22120.20", "0.00", "0.00"]);
  });
});
