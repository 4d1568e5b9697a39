import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { manualFrames } from "../test/manualFrames";
import type { ShownAssistance } from "./assistance";
import { AssistanceFeed } from "./assistanceFeed";
import { FLASH_MS } from "./flash";
import { HUMAN_TURN } from "./turn";
import { HUMAN_TURN_COLOUR } from "./turnLook";

const CONTEXT = {
  goalNames: ["mug", null],
  keys: { ArrowUp: "soft puff", ArrowDown: "soft sip", n: "hard sip" },
  hasInterface: true,
  blends: true,
  takesTurns: false,
};
const frame = (alpha: number, belief: number[], reason?: string): ShownAssistance => ({
  belief,
  inferredGoal: belief.indexOf(Math.max(...belief)),
  alpha,
  interface: reason ? { phiM: "hard_sip", phiOut: "none", reason } : null,
  turn: null,
});

beforeEach(() => {
  vi.useFakeTimers();
});
afterEach(() => {
  vi.useRealTimers();
});

describe("the assistance feed", () => {
  it("shows the newest frame once per animation frame, and tells its listeners only of visible changes", () => {
    const frames = manualFrames();
    const feed = new AssistanceFeed(frames);
    const listener = vi.fn();
    feed.subscribe(listener);
    feed.start(CONTEXT);
    frames.run();
    expect(feed.current()).toMatchObject({ alphaPercent: 0, goal: null, note: null, hasInterface: true, blends: true, turn: null });

    for (const alpha of [0.1, 0.2, 0.3]) feed.push(frame(alpha, [0.8, 0.2]));
    expect(frames.pending).toBe(1); // three messages, one frame
    expect(feed.latest()?.alpha).toBe(0.3);
    frames.run();
    expect(feed.current()).toEqual({
      alphaPercent: 30,
      goal: { index: 0, name: "mug", percent: 80 },
      note: null,
      hasInterface: true,
      blends: true,
      turn: null,
    });
    const calls = listener.mock.calls.length;

    const before = feed.current();
    feed.push(frame(0.301, [0.801, 0.199])); // the same when rounded
    frames.run();
    expect(feed.current()).toBe(before);
    expect(listener).toHaveBeenCalledTimes(calls);

    feed.push(frame(0.5, [0.1, 0.9]));
    frames.run();
    expect(feed.current().goal).toEqual({ index: 1, name: "goal 2", percent: 90 });
    expect(listener).toHaveBeenCalledTimes(calls + 1);
  });

  it("flashes the interface layer's intervention for a moment", () => {
    const frames = manualFrames();
    const feed = new AssistanceFeed(frames);
    feed.start(CONTEXT);
    feed.push(frame(0, [0.5, 0.5], "filtered"));
    feed.push(frame(0, [0.5, 0.5], "agrees")); // the next tick, before the next animation frame
    frames.run();
    expect(feed.current().note).toBe("Blocked: hard sip");
    vi.advanceTimersByTime(FLASH_MS - 10);
    frames.run();
    expect(feed.current().note).toBe("Blocked: hard sip");
    vi.advanceTimersByTime(10);
    frames.run();
    expect(feed.current().note).toBeNull();
  });

  it("is the participant's turn before the first frame of a turn-taking trial, and no one's without turn taking", () => {
    const frames = manualFrames();
    const feed = new AssistanceFeed(frames);
    feed.start(CONTEXT);
    frames.run();
    expect(feed.turn()).toBeNull();
    expect(feed.current().turn).toBeNull();
    feed.start({ ...CONTEXT, takesTurns: true });
    frames.run();
    expect(feed.turn()).toEqual(HUMAN_TURN);
    expect(feed.current().turn).toEqual({ turn: "human", text: "Your turn", colour: HUMAN_TURN_COLOUR });
    feed.push({ ...frame(0, [0.5, 0.5]), turn: { turn: "countdown", countdownLeft: 0.25, countdownProgress: 0.5 } });
    frames.run();
    expect(feed.turn()?.turn).toBe("countdown");
    expect(feed.current().turn?.text).toBe("Robot's turn in 1\u00a0s");
  });

  it("starts afresh on a new connection, and stops without a frame pending", () => {
    const frames = manualFrames();
    const feed = new AssistanceFeed(frames);
    feed.start(CONTEXT);
    feed.push(frame(0.4, [0.9, 0.1], "filtered"));
    frames.run();
    feed.start(CONTEXT);
    expect(feed.latest()).toBeNull();
    frames.run();
    expect(feed.current()).toMatchObject({ alphaPercent: 0, goal: null, note: null });
    feed.push(frame(0.4, [0.9, 0.1], "filtered"));
    feed.stop();
    expect(frames.pending).toBe(0);
  });
});
