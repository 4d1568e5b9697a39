import type { DeviceFeed } from "./deviceFeed";
import { type KeyState, tapKey } from "./keys";
import type { LatencyTracker } from "./latency";
import type { ClientMessage } from "./protocol";

/** The part of `LiveSocket` input goes out through. */
export interface InputSocket {
  readonly isOpen: boolean;
  send(message: ClientMessage): boolean;
}

/**
 * What a live trial sends: the held keys and their transitions (`keys`), with the pad's fields
 * (`feed`), over the connection `useLiveSocket` attaches (`socket`). Created once per trial; the
 * keyboard, the pad and the on-screen buttons (`useInputFeed`) and the connection's welcome and
 * done all go through it.
 */
export class InputSender {
  /** The connection, while there is one (set by `useLiveSocket`). */
  socket: InputSocket | null = null;
  /** When input last went out (`performance.now()`), null since the last welcome: the heartbeat's clock. */
  lastSentAt: number | null = null;

  constructor(
    readonly keys: KeyState,
    readonly feed: DeviceFeed | null,
    private readonly latency: LatencyTracker,
    private readonly onSent: (seq: number) => void,
  ) {}

  /** Sends the current input (held keys and transitions) if the connection is up; drops the transitions if not. */
  readonly send = (): void => {
    const socket = this.socket;
    if (!socket?.isOpen) {
      this.keys.dropPending();
      return;
    }
    const now = performance.now();
    const message = { ...this.keys.nextInput(now), ...this.feed?.fields() };
    if (socket.send(message)) {
      this.feed?.markSent();
      this.latency.inputSent(message.seq, now);
      this.lastSentAt = now;
      this.onSent(message.seq);
    }
  };

  /** An on-screen button's key: pressed and released through the keyboard's path. */
  readonly press = (key: string): void => {
    tapKey(this.keys, key, performance.now(), this.send);
  };

  /** Tells the server whether the page is hidden. */
  visibility(hidden: boolean): void {
    this.socket?.send({ v: 1, type: "visibility", hidden });
  }

  /** A new connection was welcomed: presses while disconnected are stale, so is the pad's state (the server starts its device afresh). */
  restart(): void {
    this.keys.dropPending();
    this.feed?.restart();
    this.lastSentAt = null;
  }

  /** The trial is over: nothing is held any more, and nothing more goes out. */
  finish(): void {
    this.keys.releaseAll(performance.now());
    this.keys.dropPending();
  }
}
