import { describe, expect, it } from "vitest";
import { heartbeatDue, KeyState, MAX_EVENTS, normaliseKey, shouldPreventDefault, startsHold, tapKey } from "./keys";
import type { InputMessage } from "./protocol";

const ev = (key: string, mods: Partial<{ ctrlKey: boolean; metaKey: boolean; altKey: boolean }> = {}) => ({
  key,
  ctrlKey: false,
  metaKey: false,
  altKey: false,
  ...mods,
});

describe("KeyState", () => {
  it("turns presses and releases into held keys and transitions, with increasing seq", () => {
    const k = new KeyState();
    expect(k.down("ArrowRight", 10)).toBe(true);
    expect(k.down("ArrowRight", 20)).toBe(false); // auto-repeat changes nothing
    expect(k.down("w", 30)).toBe(true);
    const first = k.nextInput(35);
    expect(first).toEqual({
      v: 1,
      type: "input",
      seq: 1,
      t: 35,
      keys: ["ArrowRight", "w"],
      events: [
        { key: "ArrowRight", down: true, t: 10 },
        { key: "w", down: true, t: 30 },
      ],
    });
    // A heartbeat: same keys, no transitions.
    expect(k.nextInput(135)).toMatchObject({ seq: 2, keys: ["ArrowRight", "w"], events: [] });
    expect(k.up("ArrowRight", 140)).toBe(true);
    expect(k.up("ArrowRight", 141)).toBe(false);
    expect(k.nextInput(150)).toMatchObject({ seq: 3, keys: ["w"], events: [{ key: "ArrowRight", down: false, t: 140 }] });
  });

  it("matches letters case-insensitively, so Shift and Caps Lock do not strand a key", () => {
    const k = new KeyState();
    k.down("W", 1); // Shift held
    expect(k.keys()).toEqual(["w"]);
    expect(k.up("w", 2)).toBe(true); // Shift released before the letter
    expect(k.keys()).toEqual([]);
    expect(normaliseKey(" ")).toBe(" ");
    expect(normaliseKey("ArrowUp")).toBe("ArrowUp");
  });

  it("ignores modifiers and keys without meaning", () => {
    const k = new KeyState();
    for (const key of ["Shift", "Control", "Meta", "Alt", "CapsLock", "Dead", "Unidentified", ""]) expect(k.down(key, 1)).toBe(false);
    expect(k.keys()).toEqual([]);
  });

  it("releases every key at once (window blur) with one transition each", () => {
    const k = new KeyState();
    k.down("a", 1);
    k.down("ArrowUp", 2);
    k.nextInput(3);
    expect(k.releaseAll(9)).toBe(true);
    expect(k.releaseAll(10)).toBe(false);
    const msg = k.nextInput(11);
    expect(msg.keys).toEqual([]);
    expect(msg.events).toEqual([
      { key: "a", down: false, t: 9 },
      { key: "ArrowUp", down: false, t: 9 },
    ]);
  });

  it("drops transitions that could not be sent, but keeps what is held", () => {
    const k = new KeyState();
    k.down("d", 1);
    k.dropPending();
    expect(k.nextInput(2)).toMatchObject({ keys: ["d"], events: [] });
  });

  it("never queues more transitions than the server accepts", () => {
    const k = new KeyState();
    for (let i = 0; i < 50; i += 1) {
      k.down("x", i);
      k.up("x", i + 0.5);
    }
    const events = k.nextInput(100).events;
    expect(events).toHaveLength(MAX_EVENTS);
    expect(events[events.length - 1]).toEqual({ key: "x", down: false, t: 49.5 });
  });
});

describe("browser defaults", () => {
  it("prevents scrolling and focus keys, but not browser shortcuts", () => {
    for (const key of ["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", " ", "PageUp", "PageDown", "Tab"])
      expect(shouldPreventDefault(ev(key))).toBe(true);
    expect(shouldPreventDefault(ev("w"))).toBe(false);
    expect(shouldPreventDefault(ev("Tab", { altKey: true }))).toBe(false);
    expect(shouldPreventDefault(ev("ArrowLeft", { metaKey: true }))).toBe(false);
  });

  it("does not track Ctrl/Cmd chords (their keyup may never come)", () => {
    expect(startsHold(ev("s", { metaKey: true }))).toBe(false);
    expect(startsHold(ev("r", { ctrlKey: true }))).toBe(false);
    expect(startsHold(ev("ArrowUp", { altKey: true }))).toBe(true);
  });
});

describe("tapKey", () => {
  /** The input messages a key state sends, as the trial host sends them (`nextInput` per send). */
  const sender = (state: KeyState) => {
    const sent: InputMessage[] = [];
    return { sent, send: () => sent.push(state.nextInput(100)) };
  };

  it("sends the same messages as the keyboard's keydown and keyup of that key", () => {
    const keyboard = new KeyState();
    const typed = sender(keyboard);
    if (keyboard.down("Enter", 100)) typed.send();
    if (keyboard.up("Enter", 100)) typed.send();

    const button = new KeyState();
    const tapped = sender(button);
    expect(tapKey(button, "Enter", 100, tapped.send)).toBe(true);
    expect(tapped.sent).toEqual(typed.sent);
    expect(tapped.sent.map((m) => [m.keys, m.events])).toEqual([
      [["Enter"], [{ key: "Enter", down: true, t: 100 }]],
      [[], [{ key: "Enter", down: false, t: 100 }]],
    ]);
    expect(button.isHeld("Enter")).toBe(false);
  });

  it("sends nothing while the key is held on the keyboard (that press went already)", () => {
    const state = new KeyState();
    state.down("Enter", 10);
    state.nextInput(10);
    const { sent, send } = sender(state);
    expect(tapKey(state, "Enter", 20, send)).toBe(false);
    expect(sent).toEqual([]);
    expect(state.isHeld("Enter")).toBe(true);
  });
});

describe("heartbeatDue", () => {
  it("is due at once, then every 100 ms (with a little slack)", () => {
    expect(heartbeatDue(0, null)).toBe(true);
    expect(heartbeatDue(50, 0)).toBe(false);
    expect(heartbeatDue(96, 0)).toBe(true);
    expect(heartbeatDue(250, 200)).toBe(false);
  });
});
