import { useCallback, useEffect, useLayoutEffect, useMemo, useRef, useState, type ReactElement } from "react";
import type { SessionState, TrialSpec } from "../api/types";
import { Continuation } from "../components/Continuation";
import { Header } from "../components/Header";
import { SafeHtml } from "../components/SafeHtml";
import { continueLabel } from "../lib/spec";
import { ActivePlaceholder } from "../components/ActivePlaceholder";
import type { StimulusProps } from "../stimuli/types";
import { parseShownAssistance } from "./assistance";
import { AssistanceFeed } from "./assistanceFeed";
import { AssistancePanel } from "./AssistancePanel";
import { goalNames } from "./assistanceText";
import type { InputSpec } from "../input/spec";
import { useGamepad } from "../input/useGamepad";
import { DeviceFeed, readsGamepad } from "./deviceFeed";
import { DevicePanel } from "./DevicePanel";
import { computeHud, EMPTY_HUD, sameHud, type Hud } from "./hud";
import { SnapshotBuffer } from "./interpolate";
import { keyHelpRows } from "./keyHelp";
import { HEARTBEAT_MS, heartbeatDue, KeyState, shouldPreventDefault, startsHold, tapKey } from "./keys";
import { windowLatencyTracker } from "./latency";
import { useLiveSession, type LiveSession } from "./LiveSessionContext";
import { DISAMBIGUATE, requestKeyOf } from "./modeRequest";
import { ModeRequestButton } from "./ModeRequestButton";
import { liveTrialUrl, type Control, type DoneMessage, type JsonObject, type WorldEvent } from "./protocol";
import { isRecord } from "../lib/records";
import { modeColour, textOn, type ModeInfo, type Painter, type PainterKind, type WorldRenderer } from "./renderer";
import { LiveSocket, type LiveStatus } from "./socket";
import { takesTurns, type Turn } from "./turn";
import { drawTurnFrame } from "./turnFrame";
import { turnColour } from "./turnLook";
import { canvasSize, WorldView } from "./view";

declare global {
  interface Window {
    /** The running live trial, for the browser tests and the benchmark. */
    __remotehriLive?: {
      trialIndex: number;
      status: LiveStatus["kind"];
      resumed: boolean;
      tick: number;
      t: number;
      ack: number;
      /** The `seq` of the newest input message sent (-1: none yet): once `ack` reaches it, a tick has applied it. */
      sent: number;
      scene: JsonObject | null;
      snapshot: JsonObject | null;
      events: WorldEvent[];
      done: boolean;
      success: boolean | null;
      /** The newest snapshot's `assistance` (shared-control trials), as sent. */
      assistance: JsonObject | null;
      /** The welcome's `assistance`: the shared-control back end's configuration. */
      assistanceConfig: JsonObject | null;
      /** Whose turn it is (chapter 6's turn taking); null without it. */
      turn: Turn | null;
    };
  }
}

/** The canvas is never taller than this fraction of the window. */
const MAX_HEIGHT_FRACTION = 0.72;
/** Room kept under the canvas for the note and the legend, so both stay above the fold. */
const BELOW_CANVAS_PX = 84;
/** The smallest world drawn, however little room the viewport leaves. */
const MIN_CANVAS_PX = 240;
/** A key press right after the goal does not skip the post-trial text: the continuation waits this long. */
const CONTINUE_ARM_MS = 600;
/** Event messages stay this long (ms). */
const NOTE_MS = 1800;

interface WorldState<Scene> {
  scene: Scene;
  control: Control;
  tickHz: number;
  resumed: boolean;
  /** The world's control modes and mode-switching paradigm (for the device help). */
  modeCount: number;
  paradigm: string;
}

/** The trial's assistive device (`spec.input`), if it names one. */
function inputOf(spec: TrialSpec): InputSpec | null {
  const input = (spec as { input?: unknown }).input;
  return isRecord(input) && typeof input.device === "string" ? (input as unknown as InputSpec) : null;
}

/** A live (websocket-driven) stimulus component for one world renderer. */
export function liveStimulus<Scene, Snap>(renderer: WorldRenderer<Scene, Snap>): (props: StimulusProps<TrialSpec>) => ReactElement {
  // biome-ignore lint/correctness/noComponentHookFactories: called once per renderer when the registry loads (a stable component per stimulus type), never during a render.
  function LiveStimulus(props: StimulusProps): ReactElement {
    const session = useLiveSession();
    // Without a session (a component test, a preview) there is nothing to connect to.
    if (!session) return <ActivePlaceholder {...props} />;
    return <LiveTrial {...props} session={session} renderer={renderer} />;
  }
  return LiveStimulus;
}

interface LiveTrialProps<Scene, Snap> extends StimulusProps {
  session: LiveSession;
  renderer: WorldRenderer<Scene, Snap>;
  /** Where the websocket goes (default: this page's host). */
  url?: string;
}

/**
 * Hosts one live trial: connects, sends the participant's keys, draws the world on every
 * animation frame between the last two snapshots, shows mode, key help and progress, and on
 * `done` the post-trial text and the way on. The server stores the result itself.
 */
export function LiveTrial<Scene, Snap>({ trial, spec, filesBase, session, renderer, url }: LiveTrialProps<Scene, Snap>) {
  const [status, setStatus] = useState<LiveStatus>({ kind: "connecting", attempt: 0 });
  const [world, setWorld] = useState<WorldState<Scene> | null>(null);
  const [hud, setHud] = useState<Hud>(EMPTY_HUD);
  const [note, setNote] = useState<string | null>(null);
  const [done, setDone] = useState<DoneMessage | null>(null);
  const [armed, setArmed] = useState(false);
  const [problem, setProblem] = useState<string | null>(null);
  const [serverError, setServerError] = useState<string | null>(null);
  const [paintedWith, setPaintedWith] = useState<PainterKind>("canvas2d");
  const [assisted, setAssisted] = useState(false);

  const worldRef = useRef<WorldState<Scene> | null>(null);
  const buffer = useMemo(() => new SnapshotBuffer<Snap>(1 / 60), []);
  const keys = useMemo(() => new KeyState(), []);
  const latency = useMemo(() => windowLatencyTracker(), []);
  const assistance = useMemo(() => new AssistanceFeed(), []);
  const device = useMemo(() => inputOf(spec), [spec]);
  const feed = useMemo(() => (readsGamepad(device) ? new DeviceFeed(device) : null), [device]);
  const socketRef = useRef<LiveSocket | null>(null);
  const lastSentAt = useRef<number | null>(null);
  const hudRef = useRef<Hud>(EMPTY_HUD);
  const noteRef = useRef<{ text: string; until: number } | null>(null);
  const canvasRef = useRef<HTMLCanvasElement | null>(null);
  const wrapRef = useRef<HTMLDivElement | null>(null);
  const doneRef = useRef<HTMLDivElement | null>(null);
  const viewRef = useRef<WorldView | null>(null);
  const sessionRef = useRef(session);
  sessionRef.current = session;

  const debug = useCallback(
    (patch: Partial<NonNullable<Window["__remotehriLive"]>>) => {
      if (typeof window === "undefined") return;
      const base = window.__remotehriLive?.trialIndex === trial.trial_index ? window.__remotehriLive : undefined;
      window.__remotehriLive = {
        trialIndex: trial.trial_index,
        status: "connecting",
        resumed: false,
        tick: 0,
        t: 0,
        ack: -1,
        sent: -1,
        scene: null,
        snapshot: null,
        events: [],
        done: false,
        success: null,
        assistance: null,
        assistanceConfig: null,
        turn: null,
        ...base,
        ...patch,
      };
    },
    [trial.trial_index],
  );

  /** Sends the current input (held keys and transitions) if the connection is up. */
  const sendInput = useCallback(() => {
    const socket = socketRef.current;
    if (!socket?.isOpen) {
      keys.dropPending();
      return;
    }
    const now = performance.now();
    const message = { ...keys.nextInput(now), ...feed?.fields() };
    if (socket.send(message)) {
      feed?.markSent();
      latency.inputSent(message.seq, now);
      lastSentAt.current = now;
      debug({ sent: message.seq });
    }
  }, [keys, latency, feed, debug]);

  /** An on-screen button's key: pressed and released through the keyboard's path. */
  const pressOnScreen = useCallback(
    (key: string) => {
      tapKey(keys, key, performance.now(), sendInput);
    },
    [keys, sendInput],
  );

  const showEvents = useCallback(
    (events: WorldEvent[], scene: Scene) => {
      if (!renderer.describeEvent) return;
      for (const event of events) {
        const text = renderer.describeEvent(event, scene);
        if (!text) continue;
        const now = performance.now();
        const current = noteRef.current;
        noteRef.current = { text, until: now + NOTE_MS };
        if (!current || current.text !== text || current.until < now) setNote(text);
      }
    },
    [renderer],
  );

  // --- the connection ---
  // biome-ignore lint/correctness/useExhaustiveDependencies: one connection per mounted trial (the TrialView is keyed by trial index); what it reads changes with the trial, which remounts.
  useEffect(() => {
    const target = url ?? liveTrialUrl(window.location, session.creds.session_id, trial.trial_index);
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
          keys.dropPending(); // presses while disconnected are stale
          feed?.restart(); // so is the pad's state: the server starts its device afresh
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
          // The server starts from "nothing held": tell it what is held now.
          lastSentAt.current = null;
          queueMicrotask(() => {
            // A connection made while the tab is in the background starts hidden.
            if (document.visibilityState === "hidden") socketRef.current?.send({ v: 1, type: "visibility", hidden: true });
            sendInput();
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
          if (message.events.length) showEvents(message.events, state.scene);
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
          keys.releaseAll(performance.now());
          keys.dropPending();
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
    socket.start();
    const online = () => socket.reconnectNow();
    window.addEventListener("online", online);
    return () => {
      window.removeEventListener("online", online);
      socket.stop();
      socketRef.current = null;
      assistance.stop();
    };
  }, []);

  // What the session does next when the connection ends without a `done`.
  useEffect(() => {
    if (status.kind === "unauthorized") sessionRef.current.unauthorized(status.message || "The session could not be verified.");
    else if (status.kind === "not_current") sessionRef.current.refresh();
    else if (status.kind === "finished" && !done) sessionRef.current.refresh();
  }, [status, done]);

  const running =
    done === null &&
    status.kind !== "unauthorized" &&
    status.kind !== "not_current" &&
    status.kind !== "stopped" &&
    status.kind !== "failed" &&
    status.kind !== "gave_up";

  // --- the keyboard ---
  useEffect(() => {
    if (!running) return;
    const onKeyDown = (event: KeyboardEvent) => {
      if (shouldPreventDefault(event)) event.preventDefault();
      if (event.repeat || !startsHold(event)) return;
      if (keys.down(event.key, performance.now())) sendInput();
    };
    const onKeyUp = (event: KeyboardEvent) => {
      if (shouldPreventDefault(event)) event.preventDefault();
      if (keys.up(event.key, performance.now())) sendInput();
    };
    const releaseAll = () => {
      if (keys.releaseAll(performance.now())) sendInput();
    };
    const onVisibility = () => {
      const hidden = document.visibilityState === "hidden";
      if (hidden) releaseAll();
      socketRef.current?.send({ v: 1, type: "visibility", hidden });
    };
    const heartbeat = setInterval(() => {
      if (socketRef.current?.isOpen && heartbeatDue(performance.now(), lastSentAt.current)) sendInput();
    }, HEARTBEAT_MS / 4);
    window.addEventListener("keydown", onKeyDown);
    window.addEventListener("keyup", onKeyUp);
    window.addEventListener("blur", releaseAll);
    document.addEventListener("visibilitychange", onVisibility);
    return () => {
      clearInterval(heartbeat);
      window.removeEventListener("keydown", onKeyDown);
      window.removeEventListener("keyup", onKeyUp);
      window.removeEventListener("blur", releaseAll);
      document.removeEventListener("visibilitychange", onVisibility);
    };
  }, [running, keys, sendInput]);

  // --- the gamepad: polled every frame, sent when what the server reads changes ---
  useGamepad(running && feed !== null && world !== null, (state) => {
    if (feed?.poll(state)) sendInput();
  });

  // --- canvas size: the container's width, the world's aspect ratio ---
  const scene = world?.scene ?? null;
  useLayoutEffect(() => {
    const wrap = wrapRef.current;
    const canvas = canvasRef.current;
    if (!wrap || !canvas || scene === null) return;
    const bounds = renderer.bounds(scene);
    const resize = () => {
      const dpr = window.devicePixelRatio || 1;
      // As tall as the viewport leaves below the canvas's top (at most 72% of it): the whole
      // world, its note and legend are in view without scrolling (a laptop's 1280x800).
      const top = wrap.getBoundingClientRect().top + window.scrollY;
      const room = Math.max(MIN_CANVAS_PX, window.innerHeight - top - BELOW_CANVAS_PX);
      const size = canvasSize(bounds, wrap.clientWidth, Math.min(window.innerHeight * MAX_HEIGHT_FRACTION, room));
      canvas.style.width = `${size.width}px`;
      canvas.style.height = `${size.height}px`;
      const w = Math.max(1, Math.round(size.width * dpr));
      const h = Math.max(1, Math.round(size.height * dpr));
      if (canvas.width !== w) canvas.width = w;
      if (canvas.height !== h) canvas.height = h;
      viewRef.current = new WorldView(bounds, size, dpr);
    };
    resize();
    const observer = typeof ResizeObserver === "undefined" ? null : new ResizeObserver(resize);
    observer?.observe(wrap);
    window.addEventListener("resize", resize);
    return () => {
      observer?.disconnect();
      window.removeEventListener("resize", resize);
    };
  }, [scene, renderer]);

  // --- drawing, on every animation frame ---
  useEffect(() => {
    if (scene === null) return;
    const canvas = canvasRef.current;
    const ctx = canvas?.getContext("2d") ?? null;
    if (!canvas || !ctx) return;
    let frame = 0;
    let lastDescribed = 0;
    let lastDpr = window.devicePixelRatio || 1;
    // The renderer's own painter (WebGL) once it has loaded; `draw` on the 2-D context until then, and without one.
    let painter: Painter<Scene, Snap> | null = null;
    let stopped = false;
    setPaintedWith("canvas2d");
    renderer.painter?.(ctx, scene).then(
      (made) => {
        if (stopped) made?.dispose();
        else if (made) {
          painter = made;
          setPaintedWith(made.kind);
        }
      },
      (error: unknown) => console.warn("live trial: the renderer's painter failed to load; drawing in 2-D", error),
    );
    const draw = () => {
      frame = requestAnimationFrame(draw);
      const now = performance.now();
      const view = viewRef.current;
      const state = worldRef.current;
      const sample = buffer.sample(now);
      if (!view || !state || !sample) return;
      if ((window.devicePixelRatio || 1) !== lastDpr) {
        lastDpr = window.devicePixelRatio || 1;
        window.dispatchEvent(new Event("resize"));
      }
      try {
        const picture = {
          scene: state.scene,
          prev: sample.prev.snapshot,
          next: sample.next.snapshot,
          alpha: sample.alpha,
          view,
          assistance: assistance.latest(),
        };
        if (painter && !painter.paint(picture)) {
          painter.dispose();
          painter = null;
          setPaintedWith("canvas2d");
        }
        if (!painter) renderer.draw(ctx, picture);
        const turn = assistance.turn();
        if (turn) {
          drawTurnFrame(ctx, turnColour(turn), view.dpr);
          const wrap = wrapRef.current;
          if (wrap && wrap.dataset.turn !== turn.turn) wrap.dataset.turn = turn.turn;
        }
      } catch (error) {
        console.error("live trial: drawing failed", error);
      }
      latency.frame(sample.next.ack, sample.alpha >= 1 ? sample.next.ack : sample.prev.ack, performance.now());
      if (now - lastDescribed > 500) {
        lastDescribed = now;
        canvas.setAttribute("aria-label", renderer.describe(state.scene, sample.next.snapshot));
      }
      const current = noteRef.current;
      if (current && current.until < now) {
        noteRef.current = null;
        setNote(null);
      }
    };
    frame = requestAnimationFrame(draw);
    return () => {
      stopped = true;
      cancelAnimationFrame(frame);
      painter?.dispose();
      painter = null;
    };
  }, [scene, renderer, buffer, latency, assistance]);

  // --- the end of the trial ---
  useEffect(() => {
    if (!done) return;
    doneRef.current?.focus({ preventScroll: false });
    const timer = setTimeout(() => setArmed(true), CONTINUE_ARM_MS);
    return () => clearTimeout(timer);
  }, [done]);

  const advance = useCallback(() => {
    if (done) sessionRef.current.advance(done.state as unknown as SessionState);
  }, [done]);

  const rows = useMemo(() => {
    if (!world) return [];
    const { control, scene: s } = world;
    const keyMap = renderer.hasMeaning
      ? Object.fromEntries(Object.entries(control.keys).filter(([, meaning]) => renderer.hasMeaning?.(meaning, s) ?? true))
      : control.keys;
    return keyHelpRows(keyMap, control.axes, control.actions, (meaning) => renderer.describeMeaning?.(meaning, s) ?? null);
  }, [world, renderer]);
  const legend = useMemo(() => (world && renderer.legend ? renderer.legend(world.scene) : []), [world, renderer]);
  // Keys that emulate a device (chapter 4: "soft puff") mean nothing to the world's renderer,
  // which therefore cannot say when they work: show them all as available. The request key
  // is the server's, not a device's, and works in every mode.
  const emulated = world !== null && Object.values(world.control.keys).some((m) => !isWorldMeaning(m, world.control) && m !== DISAMBIGUATE);
  const active = hud.active === null || emulated ? null : new Set(hud.active);
  const requestKey = world ? requestKeyOf(world.control.keys) : null;

  const sidebar = done ? (
    <div className="live-done" data-testid="live-done" data-success={done.success ? "true" : "false"} ref={doneRef} tabIndex={-1}>
      <p className={done.success ? "live-outcome success" : "live-outcome"} role="status">
        {done.success ? "Goal reached!" : outcomeText(done)}
      </p>
      {spec.postText ? <SafeHtml html={spec.postText} filesBase={filesBase} className="post-text" /> : null}
      <div className="continuation">
        <Continuation mode={spec.continueWith} label={continueLabel(spec)} disabled={!armed} onContinue={advance} />
      </div>
    </div>
  ) : (
    <>
      <ModeLabel mode={hud.mode} />
      {feed && world ? (
        <DevicePanel
          feed={feed}
          spec={feed.spec}
          modeCount={world.modeCount}
          paradigm={world.paradigm}
          showSignal={device?.showSignal === true}
        />
      ) : null}
      {requestKey !== null ? <ModeRequestButton requestKey={requestKey} onPress={pressOnScreen} /> : null}
      {hud.timeLeft !== null ? (
        <p className="live-time" data-testid="live-time">
          Time left: <strong>{hud.timeLeft} s</strong>
        </p>
      ) : null}
      {hud.progress ? (
        <p className="live-progress" data-testid="live-progress">
          {hud.progress}
        </p>
      ) : null}
      {assisted ? <AssistancePanel feed={assistance} /> : null}
      {rows.length ? (
        <section className="live-keys" aria-label="Keys" data-testid="live-keys">
          <h2 className="live-keys-title">{device ? "Keys (stand-ins for your device)" : "Keys"}</h2>
          <ul className="live-keys-list">
            {rows.map((row) => {
              const inactive = active !== null && !active.has(row.meaning) && !ALWAYS_AVAILABLE.has(row.meaning);
              return (
                <li key={row.meaning} className={inactive ? "live-key inactive" : "live-key"} data-meaning={row.meaning}>
                  <span className="live-key-caps">
                    {row.keys.map((k) => (
                      <kbd key={k}>{k}</kbd>
                    ))}
                  </span>
                  <span className="live-key-text">{row.text}</span>
                  {inactive ? <span className="sr-only"> (does nothing in this mode)</span> : null}
                </li>
              );
            })}
          </ul>
          {active ? <p className="live-keys-hint">Greyed keys in italics, with dashed caps, do nothing in this control mode.</p> : null}
        </section>
      ) : null}
    </>
  );

  return (
    <>
      <Header title={spec.title} instructions={spec.instructions} filesBase={filesBase} />
      <div
        className="live-trial"
        data-testid="live-trial"
        data-live-status={done ? "done" : status.kind}
        data-resumed={world?.resumed ? "true" : "false"}
      >
        <StatusBanner
          status={status}
          serverError={serverError}
          onReconnect={() => socketRef.current?.reconnectNow()}
          onContinue={() => sessionRef.current.refresh()}
        />
        {problem ? (
          <div className="banner banner-error" role="alert" data-testid="live-problem">
            <p className="banner-text">{problem}</p>
          </div>
        ) : null}
        <div className="live-layout">
          <aside className="live-side">{sidebar}</aside>
          <div className="live-main">
            <div className="live-canvas-wrap" ref={wrapRef}>
              {world ? null : (
                <p className="live-connecting" role="status">
                  Connecting to the robot…
                </p>
              )}
              <canvas
                ref={canvasRef}
                className="live-canvas"
                data-testid="live-canvas"
                data-renderer={paintedWith}
                role="img"
                aria-label="The robot world"
                hidden={!world}
              />
            </div>
            <p className="live-note" data-testid="live-note" aria-live="polite">
              {note ?? "\u00a0"}
            </p>
            {legend.length ? (
              <ul className="live-legend" data-testid="live-legend">
                {legend.map((item) => (
                  <li key={item.text}>
                    <span className={`live-swatch ${item.shape}`} style={{ color: item.colour }} aria-hidden="true" />
                    {item.text}
                  </li>
                ))}
              </ul>
            ) : null}
          </div>
        </div>
      </div>
    </>
  );
}

/** A snapshot's trial time (s): worlds call it `time` or `t`. */
function snapshotTime(snapshot: JsonObject): number | null {
  for (const key of ["time", "t"]) {
    const v = snapshot[key];
    if (typeof v === "number" && Number.isFinite(v)) return v;
  }
  return null;
}

function outcomeText(done: DoneMessage): string {
  if (done.summary.timed_out === true) return "Time is up.";
  return "This part is over.";
}

function ModeLabel({ mode }: { mode: ModeInfo | null }) {
  if (!mode) return null;
  const colour = modeColour(mode.index);
  return (
    <>
      <div className="live-mode" data-testid="live-mode" data-mode-index={mode.index} style={{ background: colour, color: textOn(colour) }}>
        <span className="live-mode-caption">Control mode {mode.count > 1 ? `${mode.index + 1} of ${mode.count}` : ""}</span>
        <span className="live-mode-name">{mode.label}</span>
      </div>
      <p className="sr-only" aria-live="assertive" aria-atomic="true">
        Control mode: {mode.label}
      </p>
    </>
  );
}

/** Close codes after which the server's last error message says why (a refused message, a flood). */
const REFUSED = new Set([1009, 4400, 4429]);

/** What a participant can do when the page cannot go on by itself. */
const WHAT_TO_DO = "Reload the page to try again; if it keeps happening, contact the researcher and tell them what this message says.";

function StatusBanner({
  status,
  serverError,
  onReconnect,
  onContinue,
}: {
  status: LiveStatus;
  serverError: string | null;
  onReconnect: () => void;
  onContinue: () => void;
}) {
  const [now, setNow] = useState(() => Date.now());
  const retryAt = status.kind === "reconnecting" ? status.retryAt : null;
  useEffect(() => {
    if (retryAt === null) return;
    const timer = setInterval(() => setNow(Date.now()), 250);
    return () => clearInterval(timer);
  }, [retryAt]);

  if (status.kind === "reconnecting" || (status.kind === "connecting" && status.attempt > 0)) {
    const seconds = retryAt === null ? 0 : Math.max(0, Math.ceil((retryAt - now) / 1000));
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-reconnecting">
        <p className="banner-text">
          <strong>Connection to the robot lost — reconnecting…</strong> The robot waits where it is; you continue where you left off.{" "}
          <span>{retryAt === null || seconds === 0 ? "Trying now." : `Next try in ${seconds} s.`}</span>
          {serverError && status.kind === "reconnecting" && REFUSED.has(status.code) ? (
            <span className="live-server-error"> (The server said: {serverError})</span>
          ) : null}
        </p>
        <button type="button" className="btn btn-secondary" onClick={onReconnect} disabled={retryAt === null}>
          Reconnect now
        </button>
      </div>
    );
  }
  if (status.kind === "failed") {
    // trial_failed: the server stored the trial as failed and the session moved on.
    const movedOn = status.code === "trial_failed";
    const trial = status.trial ? ` (part ${status.trial.index + 1}, ${status.trial.stimulus_type}, id ${status.trial.id})` : "";
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-failed" data-code={status.code}>
        <p className="banner-text">
          <strong>This part of the study stopped because of a problem on our side.</strong>{" "}
          {movedOn ? "What you did so far is saved; you can go on with the next part." : WHAT_TO_DO}
        </p>
        <p className="banner-text live-server-error" data-testid="live-failed-message">
          The server said{trial}: {status.message || status.code}
        </p>
        {movedOn ? (
          <button type="button" className="btn btn-primary" data-testid="live-continue" onClick={onContinue}>
            Continue
          </button>
        ) : (
          <>
            <button type="button" className="btn btn-secondary" data-testid="live-try-again" onClick={onReconnect}>
              Try again
            </button>{" "}
            <button type="button" className="btn btn-secondary" onClick={() => window.location.reload()}>
              Reload the page
            </button>
          </>
        )}
      </div>
    );
  }
  if (status.kind === "gave_up") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-gave-up">
        <p className="banner-text">
          <strong>The connection to the robot could not be restored</strong> after {status.tries} tries. Check your internet connection.{" "}
          {WHAT_TO_DO}
          {status.message ? <span className="live-server-error"> (The server said: {status.message})</span> : null}
        </p>
        <button type="button" className="btn btn-secondary" data-testid="live-try-again" onClick={onReconnect}>
          Try again
        </button>{" "}
        <button type="button" className="btn btn-secondary" onClick={() => window.location.reload()}>
          Reload the page
        </button>
      </div>
    );
  }
  if (status.kind === "replaced") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-replaced">
        <p className="banner-text">
          <strong>This part of the study is open in another window or tab.</strong> Continue there, or close the other window and take it
          back here.
        </p>
        <button type="button" className="btn btn-secondary" data-testid="live-take-over" onClick={onReconnect}>
          Continue here
        </button>
      </div>
    );
  }
  if (status.kind === "not_current") {
    return (
      <div className="notice-box" role="status" data-testid="live-not-current">
        <p>This part of the study is already over; loading the next part…</p>
      </div>
    );
  }
  if (status.kind === "unauthorized") {
    return (
      <div className="banner banner-error live-banner" role="alert" data-testid="live-unauthorized">
        <p className="banner-text">{serverError ?? "Your session could not be verified."}</p>
      </div>
    );
  }
  return null;
}

/** Key help rows that are never greyed: the direct-mode row (some of its keys always work) and the request key. */
const ALWAYS_AVAILABLE: ReadonlySet<string> = new Set(["mode:*", DISAMBIGUATE]);

/** Whether a key meaning is one of the world's own (an axis direction or an action). */
function isWorldMeaning(meaning: string, control: { axes: readonly string[]; actions: readonly string[] }): boolean {
  if (meaning.startsWith("+") || meaning.startsWith("-")) return control.axes.includes(meaning.slice(1));
  return control.actions.includes(meaning);
}
