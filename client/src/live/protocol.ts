/**
 * The live-trial websocket protocol, version 1 (docs/live-protocol.md; the server's pydantic
 * models are in server/services/live/protocol.py). The server's messages are not part of the
 * OpenAPI document, so they are restated here; `scene` and `snapshot` are world-specific JSON
 * that each renderer reads (documented in the world modules under stimuli/worlds/).
 */

export type Json = string | number | boolean | null | Json[] | { [key: string]: Json };
export type JsonObject = { [key: string]: Json };

export const PROTOCOL_VERSION = 1;

export interface KeyEventMessage {
  key: string;
  down: boolean;
  /** performance.now() of the transition (ms). */
  t: number;
}

export interface HelloMessage {
  v: 1;
  type: "hello";
  token: string;
}

export interface InputMessage {
  v: 1;
  type: "input";
  seq: number;
  t: number;
  keys: string[];
  events: KeyEventMessage[];
}

export interface VisibilityMessage {
  v: 1;
  type: "visibility";
  hidden: boolean;
}

export interface PingMessage {
  v: 1;
  type: "ping";
  t: number;
}

export type ClientMessage = HelloMessage | InputMessage | VisibilityMessage | PingMessage;

export interface Control {
  axes: string[];
  actions: string[];
  /** Key (`KeyboardEvent.key`, letters lower case) -> what it does (`+x`, `mode_next`, …). */
  keys: Record<string, string>;
}

export interface WelcomeMessage {
  v: 1;
  type: "welcome";
  trial_index: number;
  tick_hz: number;
  tick: number;
  resumed: boolean;
  scene: JsonObject;
  snapshot: JsonObject;
  control: Control;
}

/** A world event (`kind`: `collision`, `blocked`, `mode_switch`, `goal`, …). */
export type WorldEvent = { kind: string } & JsonObject;

export interface SnapshotMessage {
  v: 1;
  type: "snapshot";
  tick: number;
  /** Trial time, seconds. */
  t: number;
  /** `seq` of the last input applied. */
  ack: number;
  snapshot: JsonObject;
  events: WorldEvent[];
}

export interface DoneMessage {
  v: 1;
  type: "done";
  success: boolean;
  summary: JsonObject;
  /** The SessionState that follows the stored result. */
  state: JsonObject;
}

export interface ErrorMessage {
  v: 1;
  type: "error";
  code: string;
  message: string;
  path?: string | null;
}

export interface PongMessage {
  v: 1;
  type: "pong";
  t: number;
  server_t: number;
}

export type ServerMessage = WelcomeMessage | SnapshotMessage | DoneMessage | ErrorMessage | PongMessage;

/** Websocket close codes of the protocol. */
export const CloseCode = {
  NORMAL: 1000,
  GOING_AWAY: 1001,
  TOO_BIG: 1009,
  BAD_REQUEST: 4400,
  UNAUTHORIZED: 4401,
  NOT_CURRENT: 4404,
  REPLACED: 4409,
  FLOOD: 4429,
} as const;

function isObject(value: unknown): value is Record<string, unknown> {
  return typeof value === "object" && value !== null && !Array.isArray(value);
}

/** Parses one text frame from the server; null for anything that is not a known v1 message. */
export function parseServerMessage(text: string): ServerMessage | null {
  let data: unknown;
  try {
    data = JSON.parse(text);
  } catch {
    return null;
  }
  if (!isObject(data) || typeof data.type !== "string") return null;
  switch (data.type) {
    case "welcome":
      return isObject(data.scene) && isObject(data.snapshot) && isObject(data.control) && typeof data.tick_hz === "number"
        ? (data as unknown as WelcomeMessage)
        : null;
    case "snapshot":
      return isObject(data.snapshot) && typeof data.t === "number" && typeof data.ack === "number" && Array.isArray(data.events)
        ? (data as unknown as SnapshotMessage)
        : null;
    case "done":
      return isObject(data.state) && typeof data.success === "boolean" ? (data as unknown as DoneMessage) : null;
    case "error":
      return typeof data.code === "string" && typeof data.message === "string" ? (data as unknown as ErrorMessage) : null;
    case "pong":
      return typeof data.t === "number" ? (data as unknown as PongMessage) : null;
    default:
      return null;
  }
}

/** `ws(s)://<same host>/ws/sessions/<session_id>/trials/<trial_index>`. */
export function liveTrialUrl(location: Pick<Location, "protocol" | "host">, sessionId: string, trialIndex: number): string {
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  return `${scheme}//${location.host}/ws/sessions/${encodeURIComponent(sessionId)}/trials/${trialIndex}`;
}
