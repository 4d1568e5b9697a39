import { useMemo } from "react";
import type { InputSpec } from "../input/spec";
import type { AssistanceFeed } from "./assistanceFeed";
import { AssistancePanel } from "./AssistancePanel";
import type { DeviceFeed } from "./deviceFeed";
import { DevicePanel } from "./DevicePanel";
import type { Hud } from "./hud";
import { keyHelpRows } from "./keyHelp";
import { DISAMBIGUATE, requestKeyOf } from "./modeRequest";
import { ModeRequestButton } from "./ModeRequestButton";
import { modeColour, textOn, type ModeInfo, type WorldRenderer } from "./renderer";
import type { WorldState } from "./useLiveSocket";

interface LiveHudProps<Scene, Snap> {
  world: WorldState<Scene> | null;
  hud: Hud;
  renderer: WorldRenderer<Scene, Snap>;
  /** The trial's assistive device (`spec.input`), and its gamepad feed if it reads one. */
  device: InputSpec | null;
  feed: DeviceFeed | null;
  /** Shared control: the assistance panel shows `assistance`. */
  assisted: boolean;
  assistance: AssistanceFeed;
  /** An on-screen button's key (the mode request). */
  onPress: (key: string) => void;
}

/**
 * The side panel while the trial runs: the control mode, the device, the mode request, time
 * left and progress, the robot's assistance and the key help (keys that do nothing in this mode
 * greyed).
 */
export function LiveHud<Scene, Snap>({ world, hud, renderer, device, feed, assisted, assistance, onPress }: LiveHudProps<Scene, Snap>) {
  const rows = useMemo(() => {
    if (!world) return [];
    const { control, scene: s } = world;
    const keyMap = renderer.hasMeaning
      ? Object.fromEntries(Object.entries(control.keys).filter(([, meaning]) => renderer.hasMeaning?.(meaning, s) ?? true))
      : control.keys;
    return keyHelpRows(keyMap, control.axes, control.actions, (meaning) => renderer.describeMeaning?.(meaning, s) ?? null);
  }, [world, renderer]);
  // Keys that emulate a device (chapter 4: "soft puff") mean nothing to the world's renderer,
  // which therefore cannot say when they work: show them all as available. The request key
  // is the server's, not a device's, and works in every mode.
  const emulated = world !== null && Object.values(world.control.keys).some((m) => !isWorldMeaning(m, world.control) && m !== DISAMBIGUATE);
  const active = hud.active === null || emulated ? null : new Set(hud.active);
  const requestKey = world ? requestKeyOf(world.control.keys) : null;

  return (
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
      {requestKey !== null ? <ModeRequestButton requestKey={requestKey} onPress={onPress} /> : null}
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

/** Key help rows that are never greyed: the direct-mode row (some of its keys always work) and the request key. */
const ALWAYS_AVAILABLE: ReadonlySet<string> = new Set(["mode:*", DISAMBIGUATE]);

/** Whether a key meaning is one of the world's own (an axis direction or an action). */
function isWorldMeaning(meaning: string, control: { axes: readonly string[]; actions: readonly string[] }): boolean {
  if (meaning.startsWith("+") || meaning.startsWith("-")) return control.axes.includes(meaning.slice(1));
  return control.actions.includes(meaning);
}
