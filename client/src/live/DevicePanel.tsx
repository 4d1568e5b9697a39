/**
 * The participant's device in a live trial's sidebar: whether the pad is there (and what to do
 * if not), what each control does in this trial, and, for practice trials (`input.showSignal`),
 * the live signal with the action it reads as.
 */
import { useEffect, useMemo, useState } from "react";
import { deviceHelpRows } from "../input/deviceHelp";
import { DeviceSignal, STATUS_TEXT } from "../input/DeviceSignal";
import { isSwitchSpec, type InputSpec } from "../input/spec";
import { SwitchActionReader } from "../input/switchActions";
import type { DeviceFeed, FeedPhase } from "./deviceFeed";

/** What the participant reads in each phase of the pad. */
export const PHASE_TEXT: Readonly<Record<FeedPhase, string>> = {
  ...STATUS_TEXT,
  settling: "Let go of your device for a moment\u2026",
  live: "Your device is connected.",
};

interface DevicePanelProps {
  feed: DeviceFeed;
  spec: InputSpec;
  modeCount: number;
  paradigm: string;
  /** Show the live signal (practice trials). */
  showSignal: boolean;
}

export function DevicePanel({ feed, spec, modeCount, paradigm, showSignal }: DevicePanelProps) {
  const [view, setView] = useState(() => feed.view());
  useEffect(() => {
    let frame = 0;
    let version = feed.view().version;
    const tick = () => {
      frame = requestAnimationFrame(tick);
      const next = feed.view();
      // The phase always; the signal itself only when it is shown.
      if (next.version !== version && (showSignal || next.phase !== view.phase)) {
        version = next.version;
        setView(next);
      }
    };
    frame = requestAnimationFrame(tick);
    return () => cancelAnimationFrame(frame);
  }, [feed, showSignal, view.phase]);
  const rows = useMemo(() => deviceHelpRows(spec, modeCount, paradigm), [spec, modeCount, paradigm]);
  const reader = useMemo(() => (isSwitchSpec(spec) ? new SwitchActionReader(spec) : null), [spec]);
  const classified = reader && view.state.kind === "connected" ? reader.level(view.state.pad) : null;

  return (
    <section className="live-device" aria-label="Your device" data-testid="live-device" data-phase={view.phase}>
      <h2 className="live-keys-title">Your device</h2>
      <p className={view.phase === "live" ? "live-device-status" : "live-device-status attention"} role="status">
        {PHASE_TEXT[view.phase]}
      </p>
      {showSignal ? <DeviceSignal spec={spec} state={view.state} classified={classified} /> : null}
      <ul className="live-keys-list">
        {rows.map((row) => (
          <li key={row.control} className="live-key">
            <span className="live-key-caps">
              <kbd>{row.control}</kbd>
            </span>
            <span className="live-key-text">{row.text}</span>
          </li>
        ))}
      </ul>
    </section>
  );
}
