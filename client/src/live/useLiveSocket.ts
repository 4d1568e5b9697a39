import { type RefObject, useCallback, useEffect, useRef, useState } from "react";
import { isRecord } from "../lib/records";
import type { AssistanceFeed } from "./assistanceFeed";
import { goalNames } from "./assistanceText";
import { parseShownAssistance } from "./assistance";
import { computeHud, EMPTY_HUD, sameHud, type Hud } from "./hud";
import type { InputSender } from "./inputSender";
import type { SnapshotBuffer } from "./interpolate";
import type { LatencyTracker } from "./latency";
import { publishLive } from "./liveDebug";
import type { LiveSession } from "./LiveSessionContext";
import { liveTrialUrl, type Control, type DoneMessage, type JsonObject, type WorldEvent } from "./protocol";
import type { WorldRenderer } from "./renderer";
import { LiveSocket, type LiveStatus } from "./socket";
import { takesTurns } from "./turn";

/** The world of the newest welcome. */
export interface WorldState<Scene> {
  scene: Scene;
  control: Control;
  tickHz: number;
  resumed: boolean;
  /** The world's control modes and mode-switching paradigm (for the device help). */
  modeCount: number;
  paradigm: string;
}

export interface LiveSocketSetup<Scene, Snap> {
  session: LiveSession;
  trialIndex: number;
  renderer: WorldRenderer<Scene, Snap>;
  /** Where the websocket goes (default: this page's host). */
  url?: string | undefined;
  /** Where the snapshots go, for the draw loop. */
  buffer: SnapshotBuffer<Snap>;
  latency: LatencyTracker;
  assistance: AssistanceFeed;
  /** The input's way out: attached to the connection, restarted on each welcome, finished on `done`. */
  input: InputSender;
  /** A snapshot's world events (for the note under the canvas). */
  onEvents: (events: WorldEvent[], scene: Scene) => void;
}

export interface LiveConnection<Scene> {
  status: LiveStatus;
  /** The newest welcome's world (null before the first). */
  world: WorldState<Scene> | null;
  /** The same, set as the welcome arrives (before React renders it): what the draw loop reads. */
  worldRef: RefObject<WorldState<Scene> | null>;
  hud: Hud;
  done: DoneMessage | null;
  /** The world could not be drawn (the renderer refused the welcome). */
  problem: string | null;
  /** The server's last `error` message (cleared by a welcome). */
  serverError: string | null;
  /** Whether the trial has shared control (the welcome's `assistance`). */
  assisted: boolean;
  /** Whether the participant's input counts: connected or about to be, and not over. */
  running: boolean;
  /** Reconnect now (the participant asked to). */
  reconnect: () => void;
}

/**
 * `useLiveSocket`: one live trial's connection, from mount to unmount. Owns the `LiveSocket`
 * (hello, reconnecting with backoff, the `online` event), turns its welcome, snapshots, `done`,
 * errors and status into React state (the world, the HUD, the outcome), feeds the snapshot
 * buffer, the latency tracker and the assistance feed, publishes `window.__remotehriLive`, and
 * tells the session what to do when the connection ends without a `done`.
 *
 * `setup` is read once, at mount: one connection per mounted trial.
 */
export function useLiveSocket<Scene, Snap>(setup: LiveSocketSetup<Scene, Snap>): LiveConnection<Scene> {
  const [status, setStatus] = useState<LiveStatus>({ kind: "connecting", attempt: 0 });
  const [world, setWorld] = useState<WorldState<Scene> | null>(null);
  const [hud, setHud] = useState<Hud>(EMPTY_HUD);
  const [done, setDone] = useState<DoneMessage | null>(null);
  const [problem, setProblem] = useState<string | null>(null);
  const [serverError, setServerError] = useState<string | null>(null);
  const [assisted, setAssisted] = useState(false);

  const worldRef = useRef<WorldState<Scene> | null>(null);
  const hudRef = useRef<Hud>(EMPTY_HUD);
  const socketRef = useRef<LiveSocket | null>(null);
  const sessionRef = useRef(setup.session);
  sessionRef.current = setup.session;

  // biome-ignore lint/correctness/useExhaustiveDependencies: one connection per mounted trial (the TrialView is keyed by trial index); what it reads changes with the trial, which remounts.
  useEffect(() => {
    const { session, trialIndex, renderer, buffer, latency, assistance, input, onEvents } = setup;
    const debug = (patch: Parameters<typeof publishLive>[1]) => publishLive(trialIndex, patch);
    const target = setup.url ?? liveTrialUrl(window.location, session.creds.session_id, trialIndex);
    const socket = new LiveSocket({
      url: target,
      token: session.creds.token,
      handlers: {
        onWelcome(message, at) {
          let scene: Scene;
          let snap: Snap;
          try {
            scene = renderer.scene(message.scene);
            snap = renderer.snapshot(message.snapshot, scene);
          } catch (error) {
            setProblem(`This page cannot draw this robot world (${error instanceof Error ? error.message : String(error)}).`);
            return;
          }
          const assistanceConfig = isRecord(message.assistance) ? message.assistance : null;
          const arbitration = isRecord(assistanceConfig?.arbitration) ? assistanceConfig.arbitration : null;
          assistance.start({
            goalNames: goalNames(message.scene),
            keys: message.control.keys,
            hasInterface: isRecord(assistanceConfig?.interface),
            blends: arbitration?.type !== "none",
            takesTurns: takesTurns(assistanceConfig),
          });
          setAssisted(assistanceConfig !== null);
          const tickHz = message.tick_hz > 0 ? message.tick_hz : 60;
          const modes = message.scene.modes;
          const paradigm = message.scene.mode_switching;
          const state: WorldState<Scene> = {
            scene,
            control: message.control,
            tickHz,
            resumed: message.resumed,
            modeCount: Array.isArray(modes) ? modes.length : 1,
            paradigm: typeof paradigm === "string" ? paradigm : "bidirectional-cyclic",
          };
          worldRef.current = state;
          buffer.reset();
          buffer.setDelay(1 / tickHz);
          const t = snapshotTime(message.snapshot) ?? message.tick / tickHz;
          buffer.push({ t, tick: message.tick, ack: -1, snapshot: snap, arrivedAt: at });
          latency.reset();
          // Presses while disconnected are stale, and so is the pad's state; the server starts
          // from "nothing held": tell it what is held now.
          input.restart();
          setServerError(null);
          setWorld(state);
          const next = computeHud(renderer, scene, snap);
          hudRef.current = next;
          setHud(next);
          debug({
            status: "running",
            resumed: message.resumed,
            tick: message.tick,
            t,
            ack: -1,
            scene: message.scene,
            snapshot: message.snapshot,
            events: [],
            assistance: null,
            assistanceConfig,
            turn: assistance.turn()?.turn ?? null,
          });
          queueMicrotask(() => {
            // A connection made while the tab is in the background starts hidden.
            if (document.visibilityState === "hidden") input.visibility(true);
            input.send();
          });
        },
        onSnapshot(message, at) {
          const state = worldRef.current;
          if (!state) return;
          let snap: Snap;
          try {
            snap = renderer.snapshot(message.snapshot, state.scene);
          } catch {
            return;
          }
          buffer.push({ t: message.t, tick: message.tick, ack: message.ack, snapshot: snap, arrivedAt: at });
          const next = computeHud(renderer, state.scene, snap);
          if (!sameHud(next, hudRef.current)) {
            hudRef.current = next;
            setHud(next);
          }
          if (message.events.length) onEvents(message.events, state.scene);
          const shown = parseShownAssistance(message.assistance);
          if (shown) assistance.push(shown);
          debug({
            tick: message.tick,
            t: message.t,
            ack: message.ack,
            snapshot: message.snapshot,
            events: message.events,
            assistance: message.assistance ?? null,
            turn: assistance.turn()?.turn ?? null,
          });
        },
        onDone(message) {
          input.finish();
          setDone(message);
          debug({ done: true, success: message.success, status: "finished" });
        },
        onError(message) {
          if (message.code === "bad_message")
            console.warn("live trial: the server refused a message:", message.message, message.path ?? "");
          setServerError(message.message);
        },
        onStatus(next) {
          setStatus(next);
          debug({ status: next.kind });
        },
      },
    });
    socketRef.current = socket;
    input.socket = socket;
    socket.start();
    const online = () => socket.reconnectNow();
    window.addEventListener("online", online);
    return () => {
      window.removeEventListener("online", online);
      socket.stop();
      socketRef.current = null;
      input.socket = null;
      assistance.stop();
    };
  }, []);

  // What the session does next when the connection ends without a `done`.
  useEffect(() => {
    if (status.kind === "unauthorized") sessionRef.current.unauthorized(status.message || "The session could not be verified.");
    else if (status.kind === "not_current") sessionRef.current.refresh();
    else if (status.kind === "finished" && !done) sessionRef.current.refresh();
  }, [status, done]);

  const reconnect = useCallback(() => socketRef.current?.reconnectNow(), []);
  const running =
    done === null &&
    status.kind !== "unauthorized" &&
    status.kind !== "not_current" &&
    status.kind !== "stopped" &&
    status.kind !== "failed" &&
    status.kind !== "gave_up";
  return { status, world, worldRef, hud, done, problem, serverError, assisted, running, reconnect };
}

/** A snapshot's trial time (s): worlds call it `time` or `t`. */
function snapshotTime(snapshot: JsonObject): number | null {
  for (const key of ["time", "t"]) {
    const v = snapshot[key];
    if (typeof v === "number" && Number.isFinite(v)) return v;
  }
  return null;
}
