/** The adjustable settings of a device check: a pressure sensor's thresholds, a joystick's dead zone. */
import type { ReactNode } from "react";
import type { PressureThresholds } from "../../input/spec";
import type { SettingProblem, Settings } from "./settings";

type PressureSettingsValue = Extract<Settings, { device: "gamepad-pressure" }>;
type StickSettingsValue = Extract<Settings, { device: "gamepad-joystick" }>;

function NumberField({
  id,
  label,
  value,
  min,
  max,
  step = 0.01,
  problem,
  onChange,
}: {
  id: string;
  label: string;
  value: number;
  min: number;
  max: number;
  step?: number;
  problem: SettingProblem | undefined;
  onChange: (v: number) => void;
}) {
  const errorId = `${id}-error`;
  return (
    <label className="device-check-field">
      <span>{label}</span>
      <input
        type="number"
        data-testid={id}
        min={min}
        max={max}
        step={step}
        value={Number.isFinite(value) ? value : ""}
        aria-invalid={problem ? true : undefined}
        aria-describedby={problem ? errorId : undefined}
        onChange={(event) => onChange(event.currentTarget.value === "" ? Number.NaN : Number(event.currentTarget.value))}
      />
      {problem ? (
        <span className="device-check-error" id={errorId} role="alert">
          {problem.message}
        </span>
      ) : null}
    </label>
  );
}

const EDGES = [
  ["soft", "Soft from"],
  ["softLimit", "Soft up to"],
  ["hard", "Hard from"],
] as const;

function problemOf(problems: readonly SettingProblem[], field: string): SettingProblem | undefined {
  return problems.find((p) => p.field === field);
}

function Fieldset({ legend, children, onReset }: { legend: string; children: ReactNode; onReset: () => void }) {
  return (
    <fieldset className="device-check-settings" data-testid="device-check-settings">
      <legend>{legend}</legend>
      {children}
      <button type="button" className="btn btn-secondary" data-testid="device-check-reset" onClick={onReset}>
        Back to the study's settings
      </button>
    </fieldset>
  );
}

export function PressureSettings({
  settings,
  onChange,
  problems,
  axisCount,
  peaks,
  onReset,
}: {
  settings: PressureSettingsValue;
  onChange: (s: Settings) => void;
  problems: readonly SettingProblem[];
  axisCount: number | null;
  peaks: { puff: number; sip: number };
  onReset: () => void;
}) {
  const t = settings.thresholds;
  const set = (side: "puff" | "sip", edge: (typeof EDGES)[number][0], v: number) => {
    const thresholds: PressureThresholds = { ...t, [side]: { ...t[side], [edge]: v } };
    onChange({ ...settings, thresholds });
  };
  return (
    <Fieldset legend="Pressure thresholds (fraction of full scale)" onReset={onReset}>
      <p className="device-check-peaks" data-testid="device-check-peaks">
        Strongest so far: puff {peaks.puff.toFixed(2)}, sip {peaks.sip.toFixed(2)}. Set “hard from” a little below a firm breath.
      </p>
      {(["puff", "sip"] as const).map((side) => (
        <div key={side} className="device-check-row">
          <span className="device-check-side">{side === "puff" ? "Puff" : "Sip"}</span>
          {EDGES.map(([edge, label]) => (
            <NumberField
              key={edge}
              id={`threshold-${side}-${edge}`}
              label={label}
              value={t[side][edge]}
              min={0.01}
              max={1}
              problem={problemOf(problems, `threshold-${side}-${edge}`)}
              onChange={(v) => set(side, edge, v)}
            />
          ))}
        </div>
      ))}
      <div className="device-check-row">
        <NumberField
          id="threshold-release"
          label="A breath ends below"
          value={t.release}
          min={0.01}
          max={1}
          problem={problemOf(problems, "threshold-release")}
          onChange={(v) => onChange({ ...settings, thresholds: { ...t, release: v } })}
        />
        <NumberField
          id="pressure-axis"
          label="Gamepad axis"
          value={settings.axis}
          min={0}
          max={Math.max(0, (axisCount ?? 16) - 1)}
          step={1}
          problem={problemOf(problems, "pressure-axis")}
          onChange={(v) => onChange({ ...settings, axis: Number.isInteger(v) && v >= 0 ? v : settings.axis })}
        />
        <label className="device-check-field device-check-check">
          <input
            type="checkbox"
            data-testid="pressure-invert"
            checked={settings.invert}
            onChange={(event) => onChange({ ...settings, invert: event.currentTarget.checked })}
          />
          <span>Puffs read negative (invert)</span>
        </label>
      </div>
    </Fieldset>
  );
}

export function StickSettings({
  settings,
  onChange,
  problems,
  onReset,
}: {
  settings: StickSettingsValue;
  onChange: (s: Settings) => void;
  problems: readonly SettingProblem[];
  onReset: () => void;
}) {
  return (
    <Fieldset legend="Joystick" onReset={onReset}>
      <p className="device-check-peaks">
        Leave the stick at rest: the dot should stay inside the circle. Widen the dead zone if it does not.
      </p>
      <NumberField
        id="dead-zone"
        label="Dead zone (fraction of full deflection)"
        value={settings.deadZone}
        min={0}
        max={0.95}
        problem={problemOf(problems, "dead-zone")}
        onChange={(v) => onChange({ ...settings, deadZone: v })}
      />
    </Fieldset>
  );
}
