import { describe, expect, it } from "vitest";
import { buttonsDown, fakePads } from "../input/fakePad";
import { GamepadTracker } from "../input/gamepad";
import type { GamepadJoystick, GamepadPressure } from "../input/spec";
import { DEFAULT_THRESHOLDS } from "../input/pressure";
import { DeviceFeed, REST_FRAMES, analogAxes, readButtons, readsGamepad } from "./deviceFeed";

const PRESSURE: GamepadPressure = { device: "gamepad-pressure", axis: 1, invert: false, thresholds: DEFAULT_THRESHOLDS };
const STICK: GamepadJoystick = {
  device: "gamepad-joystick",
  axes: [0, 1],
  invert: [false, true],
  deadZone: 0.15,
  modeButtons: { "mode:0": 0, "mode:1": 3 },
};

function rig(spec: GamepadPressure | GamepadJoystick) {
  const pads = fakePads();
  const tracker = new GamepadTracker(pads.source);
  const feed = new DeviceFeed(spec);
  const poll = () => feed.poll(tracker.poll());
  return { pads, feed, poll };
}

describe("DeviceFeed", () => {
  it("reads the gamepad for every device but the keyboard's", () => {
    expect(readsGamepad(PRESSURE)).toBe(true);
    expect(readsGamepad({ device: "keys", interface: "sip-and-puff" })).toBe(false);
    expect(readsGamepad(null)).toBe(false);
    expect(analogAxes(PRESSURE)).toEqual([1]);
    expect(analogAxes(STICK)).toEqual([0, 1]);
    expect(readButtons(STICK)).toEqual([0, 3]);
    expect(readButtons({ device: "buttons", interface: "head-array" })).toEqual([0, 1, 2]);
  });

  it("sends nothing until the pad has rested, so the waking press is no mode switch", () => {
    const { pads, feed, poll } = rig(STICK);
    expect(poll()).toBe(false);
    expect(feed.phase).toBe("waiting");
    pads.connect({ buttons: buttonsDown(16, 3) }); // the press that shows the pad
    expect(poll()).toBe(false);
    expect(feed.phase).toBe("settling");
    expect(feed.fields()).toEqual({});
    pads.update(0, { buttons: buttonsDown(16), axes: [0.05, -0.04, 0.9, 0] }); // axis 2 is not read
    for (let i = 0; i < REST_FRAMES - 1; i += 1) expect(poll()).toBe(false);
    expect(feed.phase).toBe("settling");
    expect(poll()).toBe(true);
    expect(feed.phase).toBe("live");
    const { axes, buttons } = feed.fields();
    // The resting offset is off the read axes only.
    expect(axes?.[0]).toBeCloseTo(0);
    expect(axes?.[1]).toBeCloseTo(0);
    expect(axes?.[2]).toBeCloseTo(0.9);
    expect(buttons).toEqual(buttonsDown(16));
  });

  it("a push during the rest capture starts it again", () => {
    const { pads, feed, poll } = rig(PRESSURE);
    pads.connect({ buttons: buttonsDown(16, 0) });
    poll();
    pads.update(0, { buttons: buttonsDown(16), axes: [0, 0.02, 0, 0] });
    for (let i = 0; i < REST_FRAMES - 2; i += 1) poll();
    pads.update(0, { axes: [0, 0.7, 0, 0] }); // a puff before the capture ended
    poll();
    pads.update(0, { axes: [0, 0.02, 0, 0] });
    for (let i = 0; i < REST_FRAMES - 1; i += 1) poll();
    expect(feed.phase).toBe("settling");
    poll();
    expect(feed.phase).toBe("live");
    pads.update(0, { axes: [0, 0.51, 0, 0] });
    expect(poll()).toBe(true);
    // (0.51 - 0.02) / (1 - 0.02): full scale still reaches 1.
    expect(feed.fields().axes?.[1]).toBeCloseTo(0.5);
  });

  it("a soft breath is no rest for a pressure sensor: its neutral band is", () => {
    const { pads, feed, poll } = rig(PRESSURE);
    pads.connect({ buttons: buttonsDown(16, 0) });
    poll();
    pads.update(0, { buttons: buttonsDown(16), axes: [0, 0.2, 0, 0] }); // a stick would rest here
    for (let i = 0; i < 3 * REST_FRAMES; i += 1) poll();
    expect(feed.phase).toBe("settling");
    pads.update(0, { axes: [0, 0.08, 0, 0] }); // drift, below the soft threshold (0.1)
    for (let i = 0; i < REST_FRAMES; i += 1) poll();
    expect(feed.phase).toBe("live");
    expect(feed.fields().axes?.[1]).toBeCloseTo(0);
  });

  it("sends on change only, and once more when the pad goes", () => {
    const { pads, feed, poll } = rig(PRESSURE);
    pads.connect({ buttons: buttonsDown(16, 0) });
    poll();
    pads.update(0, { buttons: buttonsDown(16) });
    for (let i = 0; i < REST_FRAMES; i += 1) poll();
    feed.markSent();
    expect(poll()).toBe(false);
    pads.update(0, { axes: [0, 0.3, 0, 0] });
    expect(poll()).toBe(true);
    feed.markSent();
    expect(poll()).toBe(false);
    pads.disconnect(0);
    expect(poll()).toBe(true); // the message without axes stops the robot
    expect(feed.phase).toBe("lost");
    expect(feed.fields()).toEqual({});
    feed.markSent();
    expect(poll()).toBe(false);
  });

  it("a new connection waits for rest again, and the view's version moves with what it shows", () => {
    const { pads, feed, poll } = rig(PRESSURE);
    pads.connect({ buttons: buttonsDown(16, 0) });
    poll();
    pads.update(0, { buttons: buttonsDown(16) });
    for (let i = 0; i < REST_FRAMES; i += 1) poll();
    const live = feed.view();
    expect(live.phase).toBe("live");
    poll();
    expect(feed.view().version).toBe(live.version);
    pads.update(0, { axes: [0, 0.3, 0, 0] });
    poll();
    expect(feed.view().version).toBeGreaterThan(live.version);
    feed.restart();
    expect(feed.phase).toBe("settling");
    expect(feed.fields()).toEqual({});
  });
});
