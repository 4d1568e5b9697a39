/**
 * `<DeviceSignal>`: the live signal of the participant's device, for practice and device
 * checks. A pressure sensor shows a bar from sip (−1, left) to puff (+1, right) with its bands;
 * a joystick a square with the dead-zone circle and a dot at the stick; switches one pill each.
 * It draws what it is given: the caller polls (`useGamepad`) and re-renders.
 */

import type { JSX } from "react";
import { actionLabel, NONE } from "./actions";
import type { PadSnapshot, PadState } from "./gamepad";
import { stickDeflection, unit } from "./deadZone";
import { classifyPressure, pressureOf, type Thresholds } from "./pressure";
import { buttonActions, stickInvert, type GamepadJoystick, type GamepadPressure, type InputSpec, type SwitchButtons } from "./spec";
import "./input.css";

export interface DeviceSignalProps {
  /** The trial's `input` spec. */
  spec: InputSpec;
  /** The pad as polled, its axes already rest-corrected (`RestOffset.apply`) as they are sent. */
  state: PadState;
  /**
   * The action being produced (`SwitchActionReader.level`, `BreathReader`'s `classified`).
   * Absent or null: read from this one sample, so without the pressure's hysteresis (a
   * pressure in the hysteresis band reads soft), a pressed button's action, a joystick's
   * pressed mode button (`button:<k>`).
   */
  classified?: string | null;
}

/** The status line of each state without a pad. */
export const STATUS_TEXT = {
  waiting: "Press a button on your device so the browser can see it",
  lost: "Your device was disconnected \u2014 reconnect it and press a button",
  unsupported: "This browser cannot read game controllers (no Gamepad API) \u2014 please use a recent Chrome, Edge, Firefox or Safari",
} as const;

/** A value as the label reads it: sign and two decimals. */
export function signed(v: number): string {
  const rounded = Math.round(v * 100) / 100;
  if (rounded === 0) return "0.00";
  return `${rounded > 0 ? "+" : "\u2212"}${Math.abs(rounded).toFixed(2)}`;
}

/** Bar coordinates: value in [-1, 1] -> x in [0, 200]. */
const barX = (v: number) => 100 + 100 * unit(v);

interface Frame {
  label: string;
  classified: string;
  body: JSX.Element;
}

function Zones({ bands, side }: { bands: Thresholds["puff"]; side: 1 | -1 }) {
  const edges: [string, number, number][] = [
    ["neutral", 0, bands.soft],
    ["soft", bands.soft, bands.softLimit],
    ["hysteresis", bands.softLimit, bands.hard],
    ["hard", bands.hard, 1],
  ];
  return (
    <>
      {edges.map(([zone, from, to]) => {
        const a = barX(side * from);
        const b = barX(side * Math.min(1, to));
        return (
          <rect
            key={zone}
            className={`device-signal-zone device-signal-zone-${zone}`}
            x={Math.min(a, b)}
            y={4}
            width={Math.abs(b - a)}
            height={24}
          />
        );
      })}
    </>
  );
}

function Edge({ name, at, className = "device-signal-edge" }: { name: string; at: number; className?: string }) {
  const x = barX(at);
  return <line className={className} data-edge={name} data-at={at} x1={x} x2={x} y1={2} y2={30} />;
}

function pressureFrame(spec: GamepadPressure, pad: PadSnapshot, classified: string | null | undefined): Frame {
  const p = pressureOf(pad.axes, spec.axis, spec.invert);
  const t = spec.thresholds;
  if (p === null) {
    const label = `No pressure: the device has no axis ${spec.axis}`;
    return { label, classified: classified ?? NONE, body: <p className="device-signal-status">{label}</p> };
  }
  const action = classified ?? classifyPressure(p, t, NONE);
  const direction = p > 0 ? " (puff)" : p < 0 ? " (sip)" : "";
  const label = `Pressure ${signed(p)}${direction}: ${actionLabel(action)}`;
  const body = (
    <>
      <svg className="device-signal-bar" viewBox="-2 0 204 32" preserveAspectRatio="none" aria-hidden="true">
        <Zones bands={t.sip} side={-1} />
        <Zones bands={t.puff} side={1} />
        {(["soft", "softLimit", "hard"] as const).map((edge) => (
          <g key={edge}>
            <Edge name={`sip-${edge}`} at={-t.sip[edge]} />
            <Edge name={`puff-${edge}`} at={t.puff[edge]} />
          </g>
        ))}
        <Edge name="sip-release" at={-t.release} className="device-signal-release" />
        <Edge name="puff-release" at={t.release} className="device-signal-release" />
        <line className="device-signal-centre" x1={100} x2={100} y1={0} y2={32} />
        <rect
          className="device-signal-marker"
          data-testid="device-signal-marker"
          data-value={p}
          x={barX(p) - 2}
          y={0}
          width={4}
          height={32}
        />
      </svg>
      <div className="device-signal-ends" aria-hidden="true">
        <span>{"\u25c0 Sip"}</span>
        <span>{"Puff \u25b6"}</span>
      </div>
      <p className="device-signal-action" data-testid="device-signal-action">
        {actionLabel(action)}
      </p>
    </>
  );
  return { label, classified: action, body };
}

function Pill({ lit, text, k }: { lit: boolean; text: string; k: number }) {
  return (
    <li className={lit ? "device-signal-pill device-signal-pill-lit" : "device-signal-pill"} data-button={k} data-lit={lit}>
      {text}
    </li>
  );
}

function joystickFrame(spec: GamepadJoystick, pad: PadSnapshot, classified: string | null | undefined): Frame {
  const invert = stickInvert(spec);
  const raw = spec.axes.map((index, i) => {
    const v = unit(pad.axes[index] ?? 0);
    return invert[i] === true ? -v : v;
  });
  const [x = 0, y = 0, twist] = raw;
  const deflection = stickDeflection(pad.axes, spec);
  const moving = deflection.some((v) => v !== 0);
  const buttons = Object.entries(spec.modeButtons ?? {}).sort(([, a], [, b]) => a - b);
  const pressed = buttons.filter(([, k]) => pad.buttons[k] === true);
  const firstPressed = pressed[0];
  const action = classified ?? (firstPressed ? `button:${firstPressed[1]}` : NONE);
  const parts = [`Stick x ${signed(x)}, y ${signed(y)}`];
  if (twist !== undefined) parts.push(`twist ${signed(twist)}`);
  let label = `${parts.join(", ")}: ${moving ? "moving" : "centred (within the dead zone)"}`;
  if (pressed.length > 0) label += `; ${pressed.map(([a, k]) => `button ${k + 1} (${actionLabel(a).toLowerCase()})`).join(", ")} pressed`;
  const dz = spec.deadZone;
  const body = (
    <>
      <div className="device-signal-stick-row">
        <svg className="device-signal-stick" viewBox="-1.1 -1.1 2.2 2.2" aria-hidden="true">
          <rect className="device-signal-frame" x={-1} y={-1} width={2} height={2} />
          <line className="device-signal-centre" x1={-1} x2={1} y1={0} y2={0} />
          <line className="device-signal-centre" x1={0} x2={0} y1={-1} y2={1} />
          <circle className="device-signal-deadzone" data-testid="device-signal-deadzone" cx={0} cy={0} r={dz} />
          <circle
            className={moving ? "device-signal-dot device-signal-dot-moving" : "device-signal-dot"}
            data-testid="device-signal-dot"
            data-x={x}
            data-y={y}
            cx={x}
            cy={-y}
            r={0.08}
          />
        </svg>
        {twist !== undefined && (
          <svg className="device-signal-bar device-signal-twist" viewBox="-2 0 204 32" preserveAspectRatio="none" aria-hidden="true">
            <rect className="device-signal-zone device-signal-zone-neutral" x={barX(-dz)} y={4} width={barX(dz) - barX(-dz)} height={24} />
            <Edge name="twist-dead-zone-neg" at={-dz} />
            <Edge name="twist-dead-zone-pos" at={dz} />
            <line className="device-signal-centre" x1={100} x2={100} y1={0} y2={32} />
            <rect
              className="device-signal-marker"
              data-testid="device-signal-twist"
              data-value={twist}
              x={barX(twist) - 2}
              y={0}
              width={4}
              height={32}
            />
          </svg>
        )}
      </div>
      {buttons.length > 0 && (
        <ul className="device-signal-pills" aria-hidden="true">
          {buttons.map(([a, k]) => (
            <Pill key={a} k={k} lit={pad.buttons[k] === true} text={`Button ${k + 1} \u00b7 ${actionLabel(a)}`} />
          ))}
        </ul>
      )}
    </>
  );
  return { label, classified: action, body };
}

function buttonsFrame(spec: SwitchButtons, pad: PadSnapshot, classified: string | null | undefined): Frame {
  const mapped = [...buttonActions(spec)].sort(([a], [b]) => a - b);
  const pressed = mapped.filter(([k]) => pad.buttons[k] === true);
  const action = classified ?? pressed[0]?.[1] ?? NONE;
  const label = `Switches: ${pressed.length > 0 ? `${pressed.map(([, phi]) => actionLabel(phi)).join(", ")} pressed` : "none pressed"}`;
  const body = (
    <ul className="device-signal-pills" aria-hidden="true">
      {mapped.map(([k, phi]) => (
        <Pill key={k} k={k} lit={pad.buttons[k] === true} text={actionLabel(phi)} />
      ))}
    </ul>
  );
  return { label, classified: action, body };
}

/** The live signal of `spec`'s device in `state` (module doc). */
export function DeviceSignal({ spec, state, classified }: DeviceSignalProps) {
  const given = classified ?? null;
  if (spec.device === "keys") {
    const action = given ?? NONE;
    const label = `Keyboard device: ${actionLabel(action)}`;
    return (
      <div
        className="device-signal"
        data-testid="device-signal"
        data-state={state.kind}
        data-classified={action}
        role="img"
        aria-label={label}
      >
        <p className="device-signal-action">{label}</p>
      </div>
    );
  }
  if (state.kind !== "connected") {
    return (
      <div
        className="device-signal device-signal-off"
        data-testid="device-signal"
        data-state={state.kind}
        data-classified={given ?? NONE}
        role="status"
      >
        <p className="device-signal-status">{STATUS_TEXT[state.kind]}</p>
      </div>
    );
  }
  const frame =
    spec.device === "gamepad-pressure"
      ? pressureFrame(spec, state.pad, given)
      : spec.device === "gamepad-joystick"
        ? joystickFrame(spec, state.pad, given)
        : buttonsFrame(spec, state.pad, given);
  return (
    <div
      className={`device-signal device-signal-${spec.device}`}
      data-testid="device-signal"
      data-state={state.kind}
      data-classified={frame.classified}
      role="img"
      aria-label={frame.label}
    >
      {frame.body}
    </div>
  );
}
