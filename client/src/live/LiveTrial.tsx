import { useCallback, useMemo, useRef, useState, type ReactElement } from "react";
import type { SessionState, TrialSpec } from "../api/types";
import { ActivePlaceholder } from "../components/ActivePlaceholder";
import { Header } from "../components/Header";
import type { InputSpec } from "../input/spec";
import { isRecord } from "../lib/records";
import type { StimulusProps } from "../stimuli/types";
import { AssistanceFeed } from "./assistanceFeed";
import { DeviceFeed, readsGamepad } from "./deviceFeed";
import { InputSender } from "./inputSender";
import { SnapshotBuffer } from "./interpolate";
import { KeyState } from "./keys";
import { windowLatencyTracker } from "./latency";
import { publishLive } from "./liveDebug";
import { LiveDone } from "./LiveDone";
import { LiveHud } from "./LiveHud";
import { useLiveSession, type LiveSession } from "./LiveSessionContext";
import type { WorldRenderer } from "./renderer";
import { StatusBanner } from "./StatusBanner";
import { useCanvasView } from "./useCanvasView";
import { useDrawLoop } from "./useDrawLoop";
import { useEventNote } from "./useEventNote";
import { useInputFeed } from "./useInputFeed";
import { useLiveSocket } from "./useLiveSocket";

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
 * Hosts one live trial: connects (`useLiveSocket`), sends the participant's keys and pad
 * (`useInputFeed`), draws the world on every animation frame between the last two snapshots
 * (`useDrawLoop`), shows mode, key help and progress (`LiveHud`), and on `done` the post-trial
 * text and the way on (`LiveDone`). The server stores the result itself.
 */
export function LiveTrial<Scene, Snap>({ trial, spec, filesBase, session, renderer, url }: LiveTrialProps<Scene, Snap>) {
  const buffer = useMemo(() => new SnapshotBuffer<Snap>(1 / 60), []);
  const latency = useMemo(() => windowLatencyTracker(), []);
  const assistance = useMemo(() => new AssistanceFeed(), []);
  const device = useMemo(() => inputOf(spec), [spec]);
  const trialIndex = trial.trial_index;
  // One way out for the input per mounted trial, as there is one connection (`useLiveSocket`).
  const [input] = useState(
    () =>
      new InputSender(new KeyState(), readsGamepad(device) ? new DeviceFeed(device) : null, latency, (seq) =>
        publishLive(trialIndex, { sent: seq }),
      ),
  );
  const canvasRef = useRef<HTMLCanvasElement | null>(null);
  const wrapRef = useRef<HTMLDivElement | null>(null);
  const sessionRef = useRef(session);
  sessionRef.current = session;

  const note = useEventNote(renderer);
  const live = useLiveSocket({ session, trialIndex, renderer, url, buffer, latency, assistance, input, onEvents: note.show });
  const { status, world, hud, done } = live;
  useInputFeed(input, { running: live.running, gamepad: world !== null });
  const scene = world?.scene ?? null;
  const viewRef = useCanvasView(wrapRef, canvasRef, scene, renderer);
  const paintedWith = useDrawLoop({
    scene,
    worldRef: live.worldRef,
    renderer,
    canvasRef,
    wrapRef,
    viewRef,
    buffer,
    latency,
    assistance,
    onFrame: note.expire,
  });

  const advance = useCallback(() => {
    if (done) sessionRef.current.advance(done.state as unknown as SessionState);
  }, [done]);
  const legend = useMemo(() => (world && renderer.legend ? renderer.legend(world.scene) : []), [world, renderer]);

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
          serverError={live.serverError}
          onReconnect={live.reconnect}
          onContinue={() => sessionRef.current.refresh()}
        />
        {live.problem ? (
          <div className="banner banner-error" role="alert" data-testid="live-problem">
            <p className="banner-text">{live.problem}</p>
          </div>
        ) : null}
        <div className="live-layout">
          <aside className="live-side">
            {done ? (
              <LiveDone done={done} spec={spec} filesBase={filesBase} onContinue={advance} />
            ) : (
              <LiveHud
                world={world}
                hud={hud}
                renderer={renderer}
                device={device}
                feed={input.feed}
                assisted={live.assisted}
                assistance={assistance}
                onPress={input.press}
              />
            )}
          </aside>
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
              {note.note ?? "\u00a0"}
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
