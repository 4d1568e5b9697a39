/**
 * The live-trial websocket protocol, version 1 (docs/live-protocol.md; the server's pydantic
 * models are in server/services/live/protocol.py). The message types are generated from the
 * server's OpenAPI document, which publishes them; `scene` and `snapshot` are world-specific
 * JSON that each renderer reads (documented in the world modules under stimuli/worlds/).
 */

import type { components } from "../api/schema";

export type Json = string | number | boolean | null | Json[] | { [key: string]: Json };
export type JsonObject = { [key: string]: Json };

export const PROTOCOL_VERSION = 1;

type Schemas = components["schemas"];
/** The generated type with its free-form JSON fields typed as JSON (the schema says `unknown`). */
type WithJson<T, K extends keyof T> = Omit<T, K> & { [P in K]: JsonObject };
/** Fields the server fills in when the client leaves them out. */
type Optional<T, K extends keyof T> = Omit<T, K> & Partial<Pick<T, K>>;

export type KeyEventMessage = Schemas["KeyEvent"];
export type HelloMessage = Schemas["Hello"];
/** The client always sends its held keys and transitions, even when empty. */
export type InputMessage = Optional<Schemas["Input"], "axes" | "buttons" | "pressure"> &
  Required<Pick<Schemas["Input"], "keys" | "events">>;
export type VisibilityMessage = Schemas["Visibility"];
export type PingMessage = Schemas["Ping"];

export type ClientMessage = HelloMessage | InputMessage | VisibilityMessage | PingMessage;

/** Key (`KeyboardEvent.key`, letters lower case) -> what it does (`+x`, `mode_next`, …). */
export type Control = Schemas["Control"];

/**
 * Shared-control trials carry `assistance` (docs/shared-control.md): the back end's
 * configuration in `welcome`, belief, inferred goal and alpha in every snapshot. Others
 * send null or leave it out.
 */
type Assisted<T> = Omit<T, "assistance"> & { assistance?: JsonObject | null };

export type WelcomeMessage = Assisted<WithJson<Schemas["Welcome"], "scene" | "snapshot">>;

/** A world event (`kind`: `collision`, `blocked`, `mode_switch`, `goal`, …). */
export type WorldEvent = { kind: string } & JsonObject;

export type SnapshotMessage = Assisted<Omit<WithJson<Schemas["Snapshot"], "snapshot">, "events">> & { events: WorldEvent[] };

/** `state` is the SessionState that follows the stored result. */
export type DoneMessage = WithJson<Schemas["Done"], "summary" | "state">;

/** The trial an `error` that ends it (close 1011) names: index, id, stimulus type. */
export type FailedTrial = Schemas["FailedTrial"];

export type ErrorMessage = Optional<Schemas["Error"], "path" | "trial">;

export type PongMessage = Optional<Schemas["Pong"], "ticks">;

export type ServerMessage = WelcomeMessage | SnapshotMessage | DoneMessage | ErrorMessage | PongMessage;

/** Websocket close codes of the protocol. */
export const CloseCode = {
  NORMAL: 1000,
  GOING_AWAY: 1001,
  TOO_BIG: 1009,
  /** The trial failed (`trial_failed`), its steps could not be stored (`storage_failed`) or the server's loop failed (`internal_error`); an `error` says which. */
  INTERNAL_ERROR: 1011,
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
