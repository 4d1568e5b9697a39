import { describe, expect, it } from "vitest";
import { MAX_RECONNECT_TRIES, STABLE_CONNECTION_MS } from "./reconnect";
import { LiveSocket, type LiveStatus, type SocketLike } from "./socket";

class FakeSocket implements SocketLike {
  readyState = 0;
  sent: unknown[] = [];
  closed: number | null = null;
  onopen: ((event: unknown) => void) | null = null;
  onmessage: ((event: { data: unknown }) => void) | null = null;
  onclose: ((event: { code: number; reason: string }) => void) | null = null;
  onerror: ((event: unknown) => void) | null = null;
  send(data: string) {
    this.sent.push(JSON.parse(data));
  }
  close(code = 1000) {
    this.closed = code;
  }
  open() {
    this.readyState = 1;
    this.onopen?.({});
  }
  receive(message: object) {
    this.onmessage?.({ data: JSON.stringify({ v: 1, ...message }) });
  }
  drop(code: number) {
    this.readyState = 3;
    this.onclose?.({ code, reason: "" });
  }
}

const WELCOME = {
  type: "welcome",
  trial_index: 2,
  tick_hz: 60,
  tick: 0,
  resumed: false,
  scene: {},
  snapshot: {},
  control: { axes: [], actions: [], keys: {} },
};

function setup() {
  const sockets: FakeSocket[] = [];
  const timers: { fn: () => void; ms: number; cleared: boolean }[] = [];
  const statuses: LiveStatus[] = [];
  const seen: string[] = [];
  const clock = { now: 0 };
  const live = new LiveSocket({
    url: "ws://host/ws/sessions/s/trials/2",
    token: "tok",
    random: () => 0.5,
    now: () => clock.now,
    createSocket: () => {
      const s = new FakeSocket();
      sockets.push(s);
      return s;
    },
    setTimer: (fn, ms) => {
      const timer = { fn, ms, cleared: false };
      timers.push(timer);
      return timer;
    },
    clearTimer: (t) => {
      (t as { cleared: boolean }).cleared = true;
    },
    handlers: {
      onWelcome: () => seen.push("welcome"),
      onSnapshot: (m) => seen.push(`snapshot ${m.tick}`),
      onDone: () => seen.push("done"),
      onError: (m) => seen.push(`error ${m.code}`),
      onStatus: (s) => statuses.push(s),
    },
  });
  const runTimer = (ms: number) => {
    const t = timers.find((x) => !x.cleared && x.ms === ms);
    if (!t) throw new Error(`no pending ${ms} ms timer`);
    t.cleared = true;
    t.fn();
  };
  const advance = (ms: number) => {
    clock.now += ms;
  };
  const pending = () => timers.filter((t) => !t.cleared);
  return { live, sockets, timers, statuses, seen, runTimer, advance, pending };
}

describe("LiveSocket", () => {
  it("says hello with the token and runs once welcomed", () => {
    const { live, sockets, seen, statuses } = setup();
    live.start();
    expect(statuses.at(-1)).toEqual({ kind: "connecting", attempt: 0 });
    sockets[0]!.open();
    expect(sockets[0]!.sent).toEqual([{ v: 1, type: "hello", token: "tok" }]);
    expect(live.isOpen).toBe(false);
    sockets[0]!.receive(WELCOME);
    expect(live.isOpen).toBe(true);
    expect(live.send({ v: 1, type: "ping", t: 1 })).toBe(true);
    sockets[0]!.receive({ type: "snapshot", tick: 1, t: 0.016, ack: 0, snapshot: {}, events: [] });
    sockets[0]!.receive({ type: "nonsense" });
    expect(seen).toEqual(["welcome", "snapshot 1"]);
  });

  it("reconnects with backoff after an unexpected close, and resets the backoff once it ran a while", () => {
    const { live, sockets, statuses, runTimer, advance } = setup();
    live.start();
    sockets[0]!.open();
    sockets[0]!.receive(WELCOME);
    sockets[0]!.drop(1006);
    expect(statuses.at(-1)).toMatchObject({ kind: "reconnecting", attempt: 1, code: 1006 });
    expect(live.send({ v: 1, type: "ping", t: 1 })).toBe(false);
    runTimer(250);
    expect(sockets).toHaveLength(2);
    sockets[1]!.drop(1006); // the server is still down
    runTimer(500);
    sockets[2]!.open();
    sockets[2]!.receive({ ...WELCOME, resumed: true });
    expect(statuses.at(-1)).toEqual({ kind: "running" });
    advance(STABLE_CONNECTION_MS);
    sockets[2]!.drop(1012);
    runTimer(250);
    expect(sockets).toHaveLength(4);
  });

  it("stops at once on 1011 after an error: the failed trial is shown, not retried", () => {
    const { live, sockets, statuses, pending, seen } = setup();
    live.start();
    sockets[0]!.open();
    sockets[0]!.receive(WELCOME);
    const trial = { index: 2, id: "t3", stimulus_type: "grid-world-modes" };
    sockets[0]!.receive({ type: "error", code: "trial_failed", message: "tick 13 failed: RuntimeError: boom", path: null, trial });
    sockets[0]!.drop(1011);
    expect(seen).toEqual(["welcome", "error trial_failed"]);
    expect(statuses.at(-1)).toEqual({ kind: "failed", code: "trial_failed", message: "tick 13 failed: RuntimeError: boom", trial });
    expect(pending()).toHaveLength(0);
    expect(sockets).toHaveLength(1);
    // The participant may still ask for one more try (e.g. after storage_failed).
    live.reconnectNow();
    expect(sockets).toHaveLength(2);
  });

  it("gives up after a bounded number of abnormal closes in a row, even when each is welcomed first", () => {
    const { live, sockets, statuses, pending, advance } = setup();
    live.start();
    for (let i = 0; i <= MAX_RECONNECT_TRIES; i++) {
      sockets[i]!.open();
      sockets[i]!.receive(WELCOME); // welcomed, then dropped at once: a deterministic crash
      advance(100);
      sockets[i]!.drop(i % 2 ? 1006 : 1011); // 1011 without an error is a crash too
      if (i < MAX_RECONNECT_TRIES) {
        expect(statuses.at(-1)).toMatchObject({ kind: "reconnecting", attempt: i + 1 });
        const timer = pending().at(-1)!;
        timer.cleared = true;
        timer.fn();
      }
    }
    expect(sockets).toHaveLength(MAX_RECONNECT_TRIES + 1);
    expect(statuses.at(-1)).toEqual({
      kind: "gave_up",
      tries: MAX_RECONNECT_TRIES,
      code: MAX_RECONNECT_TRIES % 2 ? 1006 : 1011,
      message: "",
    });
    expect(pending()).toHaveLength(0);
    // "Try again" starts the tries over.
    live.reconnectNow();
    expect(sockets).toHaveLength(MAX_RECONNECT_TRIES + 2);
    expect(statuses.at(-1)).toEqual({ kind: "connecting", attempt: 0 });
  });

  it("stops on the final close codes and keeps the server's reason", () => {
    for (const [code, kind] of [
      [4409, "replaced"],
      [4401, "unauthorized"],
      [4404, "not_current"],
    ] as const) {
      const { live, sockets, statuses, timers } = setup();
      live.start();
      sockets[0]!.open();
      sockets[0]!.receive({ type: "error", code: "x", message: `closed with ${code}` });
      sockets[0]!.drop(code);
      expect(statuses.at(-1)).toEqual({ kind, message: `closed with ${code}` });
      expect(timers.filter((t) => !t.cleared)).toHaveLength(0);
    }
  });

  it("takes a replaced trial back when asked", () => {
    const { live, sockets, statuses } = setup();
    live.start();
    sockets[0]!.open();
    sockets[0]!.receive(WELCOME);
    sockets[0]!.drop(4409);
    live.reconnectNow();
    expect(sockets).toHaveLength(2);
    expect(statuses.at(-1)).toEqual({ kind: "connecting", attempt: 0 });
  });

  it("finishes on done and does not reconnect after the close that follows", () => {
    const { live, sockets, statuses, seen, timers } = setup();
    live.start();
    sockets[0]!.open();
    sockets[0]!.receive(WELCOME);
    sockets[0]!.receive({ type: "done", success: true, summary: {}, state: {} });
    sockets[0]!.drop(1006);
    expect(seen.at(-1)).toBe("done");
    expect(statuses.at(-1)).toEqual({ kind: "finished" });
    expect(timers.filter((t) => !t.cleared)).toHaveLength(0);
  });

  it("gives up an attempt that gets no welcome in time", () => {
    const { live, sockets, statuses, runTimer } = setup();
    live.start();
    sockets[0]!.open();
    runTimer(10_000);
    expect(sockets[0]!.closed).toBe(4000);
    expect(statuses.at(-1)).toMatchObject({ kind: "reconnecting", attempt: 1 });
    runTimer(250);
    expect(sockets).toHaveLength(2);
  });

  it("closes for good on stop", () => {
    const { live, sockets, statuses } = setup();
    live.start();
    sockets[0]!.open();
    sockets[0]!.receive(WELCOME);
    live.stop();
    expect(sockets[0]!.closed).toBe(1000);
    expect(statuses.at(-1)).toEqual({ kind: "stopped" });
  });
});
