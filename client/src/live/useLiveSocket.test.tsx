// @vitest-environment jsdom
import { act, cleanup, renderHook, waitFor } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { FakeWebSocket } from "../test/fakeWebSocket";
import { AssistanceFeed } from "./assistanceFeed";
import { InputSender } from "./inputSender";
import { SnapshotBuffer } from "./interpolate";
import { KeyState } from "./keys";
import { LatencyTracker } from "./latency";
import type { LiveSession } from "./LiveSessionContext";
import type { JsonObject } from "./protocol";
import { MAX_RECONNECT_TRIES } from "./reconnect";
import type { WorldRenderer } from "./renderer";
import { useLiveSocket } from "./useLiveSocket";

/** A renderer of plain JSON: a snapshot with `bad` cannot be drawn; `mode` is the HUD's mode. */
const renderer: WorldRenderer<JsonObject, JsonObject> = {
  scene: (json) => json,
  snapshot: (json) => {
    if (json.bad) throw new Error("cannot draw this");
    return json;
  },
  bounds: () => ({ x0: 0, y0: 0, width: 1, height: 1, yUp: true }),
  draw: () => undefined,
  mode: (_scene, snap) => ({ index: Number(snap.mode ?? 0), count: 2, label: `mode ${Number(snap.mode ?? 0)}` }),
  describeEvent: (event) => String(event.kind),
  describe: () => "a world",
};

const welcome = {
  type: "welcome",
  trial_index: 0,
  tick_hz: 60,
  tick: 0,
  resumed: false,
  scene: { modes: [["x"], ["y"]] },
  snapshot: { time: 0, mode: 0 },
  control: { axes: [], actions: ["right"], keys: { ArrowRight: "right" } },
};

function mount() {
  const session = {
    creds: { session_id: "s1", token: "t1" },
    advance: vi.fn(),
    refresh: vi.fn(),
    unauthorized: vi.fn(),
  } as unknown as LiveSession & {
    advance: ReturnType<typeof vi.fn>;
    refresh: ReturnType<typeof vi.fn>;
    unauthorized: ReturnType<typeof vi.fn>;
  };
  const latency = new LatencyTracker();
  const input = new InputSender(new KeyState(), null, latency, () => undefined);
  const buffer = new SnapshotBuffer<JsonObject>(1 / 60);
  const assistance = new AssistanceFeed({ request: () => 0, cancel: () => undefined });
  const onEvents = vi.fn();
  const hook = renderHook(() =>
    // A new setup object on every render, as a component passes it.
    useLiveSocket({
      session,
      trialIndex: 0,
      renderer,
      url: "ws://test/ws/sessions/s1/trials/0",
      buffer,
      latency,
      assistance,
      input,
      onEvents,
    }),
  );
  return { ...hook, session, input, buffer, onEvents };
}

const socket = (i: number) => FakeWebSocket.instances[i] as FakeWebSocket;

let restore: () => void;
beforeEach(() => {
  restore = FakeWebSocket.install();
});
afterEach(() => {
  cleanup();
  restore();
  vi.useRealTimers();
});

describe("useLiveSocket", () => {
  it("makes one connection per mount: hello, the welcome as state, the input attached and sent, closed on unmount", async () => {
    const { result, rerender, unmount, input, buffer } = mount();
    expect(FakeWebSocket.instances).toHaveLength(1);
    expect(result.current.status).toEqual({ kind: "connecting", attempt: 0 });
    expect(result.current.running).toBe(true);
    const ws = socket(0);
    expect(ws.url).toBe("ws://test/ws/sessions/s1/trials/0");
    act(() => ws.open());
    expect(ws.sent[0]).toEqual({ v: 1, type: "hello", token: "t1" });

    act(() => ws.receive(welcome));
    expect(result.current.status.kind).toBe("running");
    expect(result.current.world).toMatchObject({ tickHz: 60, resumed: false, modeCount: 2, paradigm: "bidirectional-cyclic" });
    expect(result.current.worldRef.current).toBe(result.current.world);
    expect(result.current.hud.mode?.label).toBe("mode 0");
    expect(buffer.size).toBe(1);
    expect(input.socket).not.toBeNull();
    await waitFor(() => expect(ws.inputs()).toHaveLength(1)); // what is held right after the welcome: nothing

    rerender();
    rerender();
    expect(FakeWebSocket.instances).toHaveLength(1); // a re-render is not a new connection

    unmount();
    expect(ws.closedWith).toBe(1000);
    expect(input.socket).toBeNull();
  });

  it("puts snapshots in the buffer, the HUD in state and the world events out", () => {
    const { result, buffer, onEvents } = mount();
    const ws = socket(0);
    act(() => ws.open());
    act(() => ws.receive(welcome));
    const hud = result.current.hud;
    act(() => ws.receive({ type: "snapshot", tick: 1, t: 1 / 60, ack: 1, snapshot: { time: 1 / 60, mode: 0 }, events: [] }));
    expect(result.current.hud).toBe(hud); // the same HUD: no new state
    act(() =>
      ws.receive({ type: "snapshot", tick: 2, t: 2 / 60, ack: 1, snapshot: { time: 2 / 60, mode: 1 }, events: [{ kind: "mode_switch" }] }),
    );
    expect(result.current.hud.mode?.label).toBe("mode 1");
    expect(buffer.size).toBe(3);
    expect(onEvents).toHaveBeenCalledWith([{ kind: "mode_switch" }], welcome.scene);
    expect(window.__remotehriLive).toMatchObject({ trialIndex: 0, status: "running", tick: 2, ack: 1 });
  });

  it("reconnects a bounded number of times, then gives up, and starts over when asked", () => {
    vi.useFakeTimers({ toFake: ["setTimeout", "clearTimeout", "setInterval", "clearInterval", "Date"] });
    const { result, session } = mount();
    act(() => socket(0).drop(1006));
    expect(result.current.status).toMatchObject({ kind: "reconnecting", attempt: 1, code: 1006 });
    expect(result.current.running).toBe(true);
    // No connection ever answers (each attempt times out waiting for a welcome).
    act(() => vi.advanceTimersByTime(60 * 60_000));
    expect(FakeWebSocket.instances).toHaveLength(1 + MAX_RECONNECT_TRIES);
    expect(result.current.status).toMatchObject({ kind: "gave_up", tries: MAX_RECONNECT_TRIES });
    expect(result.current.running).toBe(false);
    act(() => vi.advanceTimersByTime(60 * 60_000));
    expect(FakeWebSocket.instances).toHaveLength(1 + MAX_RECONNECT_TRIES); // it has stopped trying
    expect(session.refresh).not.toHaveBeenCalled();

    act(() => result.current.reconnect());
    expect(FakeWebSocket.instances).toHaveLength(2 + MAX_RECONNECT_TRIES);
    expect(result.current.status).toEqual({ kind: "connecting", attempt: 0 });
  });

  it("on done stops the input and leaves the session to the participant; a close without done re-reads the session", () => {
    const first = mount();
    act(() => socket(0).open());
    act(() => socket(0).receive(welcome));
    act(() => socket(0).receive({ type: "done", success: true, summary: { success: true }, state: {} }));
    expect(first.result.current.done).toMatchObject({ success: true });
    expect(first.result.current.status.kind).toBe("finished");
    expect(first.result.current.running).toBe(false);
    act(() => socket(0).drop(1000));
    expect(first.session.refresh).not.toHaveBeenCalled();
    expect(first.session.advance).not.toHaveBeenCalled(); // the participant continues
    first.unmount();

    const second = mount();
    act(() => socket(1).open());
    act(() => socket(1).receive(welcome));
    act(() => socket(1).drop(1000));
    expect(second.result.current.done).toBeNull();
    expect(second.session.refresh).toHaveBeenCalledTimes(1);
  });

  it("tells the session when the credentials are refused, and does not reconnect", () => {
    const { result, session } = mount();
    act(() => {
      socket(0).receive({ type: "error", code: "unauthorized", message: "unknown session" });
      socket(0).drop(4401);
    });
    expect(result.current.status.kind).toBe("unauthorized");
    expect(result.current.serverError).toBe("unknown session");
    expect(result.current.running).toBe(false);
    expect(session.unauthorized).toHaveBeenCalledWith("unknown session");
    expect(FakeWebSocket.instances).toHaveLength(1);
  });

  it("says so when the renderer cannot draw the welcome's world, and shows no world", () => {
    const { result } = mount();
    act(() => socket(0).open());
    act(() => socket(0).receive({ ...welcome, snapshot: { bad: true } }));
    expect(result.current.problem).toMatch(/cannot draw this robot world \(cannot draw this\)/);
    expect(result.current.world).toBeNull();
  });
});
