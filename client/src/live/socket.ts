import { CONNECT_TIMEOUT_MS, MAX_RECONNECT_TRIES, STABLE_CONNECTION_MS, closeOutcome, reconnectDelayMs } from "./reconnect";
import {
  parseServerMessage,
  type ClientMessage,
  type DoneMessage,
  type ErrorMessage,
  type FailedTrial,
  type SnapshotMessage,
  type WelcomeMessage,
} from "./protocol";

/** The part of the browser's WebSocket this module uses (a fake in the unit tests). */
export interface SocketLike {
  readonly readyState: number;
  onopen: ((event: unknown) => void) | null;
  onmessage: ((event: { data: unknown }) => void) | null;
  onclose: ((event: { code: number; reason: string }) => void) | null;
  onerror: ((event: unknown) => void) | null;
  send(data: string): void;
  close(code?: number, reason?: string): void;
}

const OPEN = 1;

export type LiveStatus =
  | { kind: "connecting"; attempt: number }
  | { kind: "running" }
  | { kind: "reconnecting"; attempt: number; retryAt: number; code: number }
  | { kind: "finished" }
  | { kind: "replaced"; message: string }
  | { kind: "unauthorized"; message: string }
  | { kind: "not_current"; message: string }
  /** Closed with 1011 after an `error`: the trial failed (`trial_failed`: the session has moved on), its steps could not be stored, or the server's loop failed. No retry. */
  | { kind: "failed"; code: string; message: string; trial: FailedTrial | null }
  /** `MAX_RECONNECT_TRIES` reconnects in a row came to nothing: the page stops trying (reload, or contact the researcher). */
  | { kind: "gave_up"; tries: number; code: number; message: string }
  | { kind: "stopped" };

export interface LiveSocketHandlers {
  onWelcome(message: WelcomeMessage, at: number): void;
  onSnapshot(message: SnapshotMessage, at: number): void;
  onDone(message: DoneMessage): void;
  /** An `error` message (bad input, or the reason of the close that follows). */
  onError(message: ErrorMessage): void;
  onStatus(status: LiveStatus): void;
}

export interface LiveSocketOptions {
  url: string;
  token: string;
  handlers: LiveSocketHandlers;
  createSocket?: (url: string) => SocketLike;
  now?: () => number;
  random?: () => number;
  setTimer?: (fn: () => void, ms: number) => unknown;
  clearTimer?: (handle: unknown) => void;
}

/**
 * One live trial's connection: hello, messages in and out, and reconnection with backoff after
 * an unexpected close (the server resumes the trial from its last logged tick).
 */
export class LiveSocket {
  private socket: SocketLike | null = null;
  private attempt = 0;
  private timer: unknown = null;
  private connectTimer: unknown = null;
  private done = false;
  private stopped = false;
  private lastError: ErrorMessage | null = null;
  /** When the running connection was welcomed (`now()`), null while there is none. */
  private welcomedAt: number | null = null;
  private status: LiveStatus = { kind: "connecting", attempt: 0 };
  private readonly createSocket: (url: string) => SocketLike;
  private readonly now: () => number;
  private readonly random: () => number;
  private readonly setTimer: (fn: () => void, ms: number) => unknown;
  private readonly clearTimer: (handle: unknown) => void;

  constructor(private readonly options: LiveSocketOptions) {
    this.createSocket = options.createSocket ?? ((url) => new WebSocket(url) as unknown as SocketLike);
    this.now = options.now ?? (() => performance.now());
    this.random = options.random ?? Math.random;
    this.setTimer = options.setTimer ?? ((fn, ms) => setTimeout(fn, ms));
    this.clearTimer = options.clearTimer ?? ((handle) => clearTimeout(handle as ReturnType<typeof setTimeout>));
  }

  get current(): LiveStatus {
    return this.status;
  }

  /** Whether input can go out now. */
  get isOpen(): boolean {
    return this.status.kind === "running" && this.socket !== null && this.socket.readyState === OPEN;
  }

  start(): void {
    this.stopped = false;
    this.connect();
  }

  /** Sends a message if the trial is running; false if it could not go out. */
  send(message: ClientMessage): boolean {
    if (!this.isOpen || !this.socket) return false;
    try {
      this.socket.send(JSON.stringify(message));
      return true;
    } catch {
      return false;
    }
  }

  /** Reconnect now (the participant asked to, the network came back, or to take the trial back from another window); the tries start over. */
  reconnectNow(): void {
    if (this.stopped || this.done) return;
    if (this.status.kind === "running" || this.status.kind === "connecting") return;
    if (this.status.kind === "unauthorized" || this.status.kind === "not_current") return;
    this.clear();
    this.attempt = 0;
    this.connect();
  }

  /** Closes for good (the component went away). */
  stop(): void {
    this.stopped = true;
    this.clear();
    const socket = this.socket;
    this.socket = null;
    if (socket) {
      detach(socket);
      try {
        socket.close(1000, "left the trial");
      } catch {
        /* already closed */
      }
    }
    this.setStatus({ kind: "stopped" });
  }

  private clear(): void {
    if (this.timer !== null) this.clearTimer(this.timer);
    if (this.connectTimer !== null) this.clearTimer(this.connectTimer);
    this.timer = null;
    this.connectTimer = null;
  }

  private setStatus(status: LiveStatus): void {
    this.status = status;
    this.options.handlers.onStatus(status);
  }

  private connect(): void {
    if (this.stopped || this.done) return;
    this.lastError = null;
    this.welcomedAt = null;
    this.setStatus({ kind: "connecting", attempt: this.attempt });
    let socket: SocketLike;
    try {
      socket = this.createSocket(this.options.url);
    } catch {
      this.scheduleReconnect(1006);
      return;
    }
    this.socket = socket;
    socket.onopen = () => {
      if (this.socket !== socket) return;
      socket.send(JSON.stringify({ v: 1, type: "hello", token: this.options.token }));
    };
    socket.onmessage = (event) => {
      if (this.socket !== socket || typeof event.data !== "string") return;
      this.onMessage(event.data);
    };
    socket.onerror = () => {
      /* a close follows */
    };
    socket.onclose = (event) => {
      if (this.socket !== socket) return;
      this.socket = null;
      detach(socket);
      this.onClose(event.code);
    };
    this.connectTimer = this.setTimer(() => {
      this.connectTimer = null;
      if (this.socket !== socket || this.status.kind === "running") return;
      // No welcome in time: give this attempt up.
      this.socket = null;
      detach(socket);
      try {
        socket.close(4000, "no welcome");
      } catch {
        /* ignore */
      }
      this.scheduleReconnect(1006);
    }, CONNECT_TIMEOUT_MS);
  }

  private onMessage(text: string): void {
    const message = parseServerMessage(text);
    if (!message) return;
    const at = this.now();
    switch (message.type) {
      case "welcome":
        if (this.connectTimer !== null) this.clearTimer(this.connectTimer);
        this.connectTimer = null;
        this.welcomedAt = at;
        this.setStatus({ kind: "running" });
        this.options.handlers.onWelcome(message, at);
        break;
      case "snapshot":
        this.options.handlers.onSnapshot(message, at);
        break;
      case "done":
        this.done = true;
        this.clear();
        this.options.handlers.onDone(message);
        this.setStatus({ kind: "finished" });
        break;
      case "error":
        this.lastError = message;
        this.options.handlers.onError(message);
        break;
      case "pong":
        break;
    }
  }

  private onClose(code: number): void {
    if (this.connectTimer !== null) this.clearTimer(this.connectTimer);
    this.connectTimer = null;
    if (this.stopped) return;
    // A connection that ran a while has recovered: its tries start over.
    if (this.welcomedAt !== null && this.now() - this.welcomedAt >= STABLE_CONNECTION_MS) this.attempt = 0;
    this.welcomedAt = null;
    const outcome = closeOutcome(code, this.done, this.lastError !== null);
    const message = this.lastError?.message ?? "";
    switch (outcome) {
      case "finished":
        if (!this.done) this.setStatus({ kind: "finished" });
        return;
      case "replaced":
        this.setStatus({ kind: "replaced", message });
        return;
      case "unauthorized":
        this.setStatus({ kind: "unauthorized", message });
        return;
      case "not_current":
        this.setStatus({ kind: "not_current", message });
        return;
      case "failed":
        this.clear();
        this.setStatus({ kind: "failed", code: this.lastError?.code ?? "", message, trial: this.lastError?.trial ?? null });
        return;
      case "reconnect":
        this.scheduleReconnect(code);
        return;
    }
  }

  private scheduleReconnect(code: number): void {
    if (this.stopped || this.done) return;
    if (this.attempt >= MAX_RECONNECT_TRIES) {
      this.setStatus({ kind: "gave_up", tries: this.attempt, code, message: this.lastError?.message ?? "" });
      return;
    }
    const delay = reconnectDelayMs(this.attempt, this.random);
    this.attempt += 1;
    this.setStatus({ kind: "reconnecting", attempt: this.attempt, retryAt: Date.now() + delay, code });
    this.timer = this.setTimer(() => {
      this.timer = null;
      this.connect();
    }, delay);
  }
}

function detach(socket: SocketLike): void {
  socket.onopen = null;
  socket.onmessage = null;
  socket.onclose = null;
  socket.onerror = null;
}
