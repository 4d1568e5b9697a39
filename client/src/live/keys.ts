import type { InputMessage, KeyEventMessage } from "./protocol";

/** Keys whose browser default (scrolling, focus moves) is prevented while a live trial runs. */
export const CAPTURED_KEYS: ReadonlySet<string> = new Set([
  "ArrowUp",
  "ArrowDown",
  "ArrowLeft",
  "ArrowRight",
  " ",
  "PageUp",
  "PageDown",
  "Home",
  "End",
  "Tab",
]);

/** Keys that are never sent: modifiers and keys without a meaning of their own. */
const IGNORED_KEYS: ReadonlySet<string> = new Set([
  "Shift",
  "Control",
  "Alt",
  "AltGraph",
  "Meta",
  "OS",
  "Fn",
  "FnLock",
  "Hyper",
  "Super",
  "Symbol",
  "SymbolLock",
  "CapsLock",
  "NumLock",
  "ScrollLock",
  "Dead",
  "Unidentified",
  "Process",
]);

/** The protocol's limits (server/services/live/protocol.py). */
export const MAX_HELD_KEYS = 32;
export const MAX_EVENTS = 64;
const MAX_KEY_LENGTH = 32;

/** A key as the server matches it: single characters in lower case (Shift or Caps Lock change nothing). */
export function normaliseKey(key: string): string {
  return key.length === 1 ? key.toLowerCase() : key;
}

/** Whether a key is sent to the server at all. */
export function isTrackedKey(key: string): boolean {
  return key.length > 0 && key.length <= MAX_KEY_LENGTH && !IGNORED_KEYS.has(key);
}

type KeyLike = Pick<KeyboardEvent, "key" | "ctrlKey" | "metaKey" | "altKey">;

/** Whether the default action of a keydown/keyup is prevented while the trial runs. */
export function shouldPreventDefault(event: KeyLike): boolean {
  if (event.ctrlKey || event.metaKey || event.altKey) return false; // browser shortcuts stay
  return CAPTURED_KEYS.has(event.key);
}

/**
 * A keydown that starts a hold. With Ctrl or Meta down the browser may never deliver the
 * keyup (macOS drops it for Cmd+key), so such presses are not tracked.
 */
export function startsHold(event: KeyLike): boolean {
  return !event.ctrlKey && !event.metaKey;
}

/**
 * The held-key set and the transitions not yet sent. Pure: the trial host feeds it DOM events
 * and sends what `nextInput` returns.
 */
export class KeyState {
  private readonly held = new Map<string, number>();
  private pending: KeyEventMessage[] = [];
  private seq = 0;

  /** A key went down; true if the held set changed (auto-repeat does not change it). */
  down(rawKey: string, t: number): boolean {
    if (!isTrackedKey(rawKey)) return false;
    const key = normaliseKey(rawKey);
    if (this.held.has(key) || this.held.size >= MAX_HELD_KEYS) return false;
    this.held.set(key, t);
    this.push({ key, down: true, t });
    return true;
  }

  /** A key went up; true if it was held. */
  up(rawKey: string, t: number): boolean {
    const key = normaliseKey(rawKey);
    if (!this.held.delete(key)) return false;
    this.push({ key, down: false, t });
    return true;
  }

  /** Every key released (window blur, hidden tab, end of the trial); true if any was held. */
  releaseAll(t: number): boolean {
    if (this.held.size === 0) return false;
    for (const key of [...this.held.keys()]) this.up(key, t);
    return true;
  }

  /** The held keys, in the order they went down. */
  keys(): string[] {
    return [...this.held.keys()];
  }

  isHeld(key: string): boolean {
    return this.held.has(normaliseKey(key));
  }

  /** Transitions not yet sent. */
  pendingEvents(): readonly KeyEventMessage[] {
    return this.pending;
  }

  /** Forget transitions that could not be sent (the connection was down): stale presses must not fire later. */
  dropPending(): void {
    this.pending = [];
  }

  /** The sequence number the next input message will carry. */
  get nextSeq(): number {
    return this.seq + 1;
  }

  /** The input message of now: held keys plus the transitions since the last one (consumed). */
  nextInput(t: number): InputMessage {
    this.seq += 1;
    const events = this.pending;
    this.pending = [];
    return { v: 1, type: "input", seq: this.seq, t, keys: this.keys(), events };
  }

  private push(event: KeyEventMessage): void {
    this.pending.push(event);
    // Never more than the server accepts: the oldest transitions go first.
    if (this.pending.length > MAX_EVENTS) this.pending.splice(0, this.pending.length - MAX_EVENTS);
  }
}

/**
 * A press and release of `key` at `t` from an on-screen button: the same transitions, in the
 * same messages (`send` after each), as the keyboard's keydown and keyup. False, and nothing
 * sent, while the key is held on the keyboard: that press has gone already.
 */
export function tapKey(state: KeyState, key: string, t: number, send: () => void): boolean {
  if (!state.down(key, t)) return false;
  send();
  state.up(key, t);
  send();
  return true;
}

/** The heartbeat period: at least one input message this often (the server stops the robot after 250 ms of silence). */
export const HEARTBEAT_MS = 100;

/** Whether the heartbeat timer should send now, given when the last input went out. */
export function heartbeatDue(now: number, lastSentAt: number | null, periodMs = HEARTBEAT_MS): boolean {
  // A little slack so a timer that fires slightly early still sends.
  return lastSentAt === null || now - lastSentAt >= periodMs - 5;
}
