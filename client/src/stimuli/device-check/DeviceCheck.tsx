import { useCallback, useEffect, useMemo, useRef, useState, type ReactNode } from "react";
import type { SpecOf } from "../../api/types";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { continueLabel } from "../../lib/spec";
import { deviceHelpRows } from "../../input/deviceHelp";
import { DeviceSignal } from "../../input/DeviceSignal";
import { sameInput, type PadSnapshot, type PadState } from "../../input/gamepad";
import { classifyPressure, pressureOf, type PressureAction } from "../../input/pressure";
import { RestOffset } from "../../input/restOffset";
import { isSwitchSpec, type InputSpec } from "../../input/spec";
import { actionLabel, SwitchActionReader } from "../../input/switchActions";
import { useGamepad } from "../../input/useGamepad";
import type { StimulusProps } from "../types";
import { PressureSettings, StickSettings } from "./SettingsForm";
import { adjustedSpec, initialSettings, responseSettings, settingProblems, type Settings } from "./settings";
import "./deviceCheck.css";

export type DeviceCheckSpec = SpecOf<"device-check">;

/** Polls at rest before the resting offset is taken (about 130 ms at 60 Hz). */
const REST_FRAMES = 8;

interface Seen {
  state: PadState;
  /** The pad with its resting offset taken off, as a live trial sends it. */
  corrected: PadSnapshot | null;
  /** The strongest puff and sip so far (after the offset), to set thresholds by. */
  peaks: { puff: number; sip: number };
  /** The pressure's band with the current thresholds (hysteresis: it depends on the last one). */
  band: PressureAction;
}

/**
 * `device-check`: finds the participant's gamepad, shows its live signal and what it reads as,
 * and lets them (or the researcher beside them) set the dead zone or the pressure thresholds
 * that later trials of the session use. Response: `stimuli/specs/device_check.py`.
 */
export function DeviceCheck({ spec, filesBase, submit, busy, rejection }: StimulusProps<DeviceCheckSpec>) {
  const input = spec.input as InputSpec;
  const gamepad = input.device !== "keys";
  const [settings, setSettings] = useState<Settings>(() => initialSettings(input));
  const shown = useMemo(() => adjustedSpec(input, settings), [input, settings]);
  const [seen, setSeen] = useState<Seen>({ state: { kind: "waiting" }, corrected: null, peaks: { puff: 0, sip: 0 }, band: "none" });
  const detected = useRef<PadSnapshot | null>(null);
  const samples = useRef(0);
  const rest = useRef<RestOffset | null>(null);
  const switches = useMemo(() => (isSwitchSpec(shown) ? new SwitchActionReader(shown) : null), [shown]);

  const onPoll = useCallback(
    (state: PadState) => {
      if (state.kind !== "connected") {
        setSeen((prev) => (prev.state.kind === state.kind ? prev : { ...prev, state, corrected: null }));
        return;
      }
      const { pad } = state;
      samples.current += 1;
      if (detected.current === null || detected.current.id !== pad.id) {
        detected.current = pad;
        rest.current = new RestOffset(
          pad.axes.map((_, i) => i),
          REST_FRAMES,
        );
      }
      const offset = rest.current;
      offset?.settle(pad.axes);
      const corrected = offset ? { ...pad, axes: offset.corrected(pad.axes) } : pad;
      setSeen((prev) => {
        let { peaks, band } = prev;
        if (shown.device === "gamepad-pressure") {
          const p = pressureOf(corrected.axes, shown.axis, shown.invert) ?? 0;
          band = classifyPressure(p, shown.thresholds, prev.band);
          if (p > peaks.puff || -p > peaks.sip) peaks = { puff: Math.max(peaks.puff, p), sip: Math.max(peaks.sip, -p) };
        }
        if (prev.state.kind === "connected" && sameInput(prev.corrected, corrected) && peaks === prev.peaks && band === prev.band)
          return prev;
        return { state, corrected, peaks, band };
      });
    },
    [shown],
  );
  useGamepad(gamepad, onPoll);

  const signalState: PadState = seen.corrected ? { kind: "connected", pad: seen.corrected } : seen.state;
  let classified: string | null = null;
  if (seen.corrected && shown.device === "gamepad-pressure") classified = seen.band;
  else if (seen.corrected && switches) classified = switches.level(seen.corrected);

  const axisCount = detected.current ? detected.current.axes.length : null;
  const problems = settingProblems(settings, axisCount);
  const found = detected.current !== null;
  const mayContinue = !busy && problems.length === 0 && (found || !gamepad || !spec.requireDevice);
  // The trials' modes are not known here: chapter 4's three one-dimensional modes, switched cyclically.
  // A joystick's mode buttons depend on the trial: only the stick is described.
  const rows = useMemo(
    () =>
      deviceHelpRows(input, 3, "bidirectional-cyclic").filter(
        (row) => input.device !== "gamepad-joystick" || row.control === "Stick" || row.control === "Twist",
      ),
    [input],
  );

  const finish = () => {
    const pad = detected.current;
    submit({
      detected: pad !== null,
      gamepad: pad
        ? { id: pad.id.slice(0, 200), mapping: pad.mapping.slice(0, 32), axes: pad.axes.length, buttons: pad.buttons.length }
        : null,
      settings: pad || !gamepad ? responseSettings(settings, spec.adjustable) : {},
      restOffset: rest.current?.ready ? rest.current.offsets() : [],
      samples: samples.current,
    });
  };

  let form: ReactNode = null;
  if (spec.adjustable && settings.device === "gamepad-pressure") {
    form = (
      <PressureSettings
        settings={settings}
        onChange={setSettings}
        problems={problems}
        axisCount={axisCount}
        peaks={seen.peaks}
        onReset={() => setSettings(initialSettings(input))}
      />
    );
  } else if (spec.adjustable && settings.device === "gamepad-joystick") {
    form = (
      <StickSettings settings={settings} onChange={setSettings} problems={problems} onReset={() => setSettings(initialSettings(input))} />
    );
  }

  const label = found || !gamepad || spec.requireDevice ? continueLabel(spec) : "Continue with the keyboard";
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      notice={
        rejection ? (
          <p className="notice-box" role="alert">
            {rejection.message}
          </p>
        ) : null
      }
      continuation={<Continuation mode="button" label={label} disabled={!mayContinue} onContinue={finish} />}
    >
      <div className="device-check" data-testid="device-check" data-detected={found ? "true" : "false"}>
        {gamepad ? (
          <>
            {found ? (
              <p className="device-check-found" data-testid="device-check-found">
                Found: <strong>{detected.current?.id}</strong>
              </p>
            ) : null}
            <DeviceSignal spec={shown} state={signalState} classified={classified} />
          </>
        ) : (
          <KeyCheck reader={switches} />
        )}
        {form}
        {rows.length ? (
          <section className="device-check-help" aria-label="What the device does">
            <h2 className="device-check-title">What the device does</h2>
            <ul>
              {rows.map((row) => (
                <li key={row.control}>
                  <kbd>{row.control}</kbd> {row.text}
                </li>
              ))}
            </ul>
          </section>
        ) : null}
        {!found && gamepad && spec.requireDevice ? (
          <p className="device-check-hint">Continue becomes available once your device is found.</p>
        ) : null}
      </div>
    </Content>
  );
}

/** A keyboard-emulating device: the action of the last key it sent. */
function KeyCheck({ reader }: { reader: SwitchActionReader | null }) {
  const [action, setAction] = useState<string | null>(null);
  useEffect(() => {
    const onKey = (event: KeyboardEvent) => {
      if (event.ctrlKey || event.metaKey || event.altKey || event.repeat) return;
      const phi = reader?.key(event.key) ?? null;
      if (phi === null) return;
      event.preventDefault();
      setAction(phi);
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [reader]);
  return (
    <p className="device-check-keys" data-testid="device-check-keys" role="status" data-action={action ?? "none"}>
      {action ? `Your device sent: ${actionLabel(action)}` : "Use your device now: each action it sends shows here."}
    </p>
  );
}
