import type { PadState } from "../../input/gamepad";
import { STATUS_TEXT } from "../../input/DeviceSignal";
import { howTo } from "./deviceHow";
import { KeyLegend } from "./KeyLegend";
import { criterionOf, maxAttempts, padDevice, trainingCount, type CalibrationSpec } from "./spec";

const DEVICE_NAMES: Readonly<Record<CalibrationSpec["device"], string>> = {
  "sip-and-puff": "sip-and-puff",
  "head-array": "head array",
};

export function deviceName(spec: CalibrationSpec): string {
  return DEVICE_NAMES[spec.device];
}

const plural = (n: number, one: string, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

/** How a prompt is answered. */
function task(spec: CalibrationSpec): string {
  const device = padDevice(spec) !== null;
  if (spec.protocol === "internal-model") {
    const how = device ? "use it on your device, click it or press its key" : "click it or press its key";
    return `Each prompt names something the robot should do: choose the ${deviceName(spec)} input you think does it (${how}).`;
  }
  return `Each prompt names a ${deviceName(spec)} input: produce it as quickly as you can with ${device ? "your device (or its key)" : "its key"}.`;
}

/** The practice before the test, if any. */
function practice(spec: CalibrationSpec): string | null {
  const n = trainingCount(spec);
  if (n === 0) return null;
  const first = spec.protocol === "internal-model" ? "First you see which input does what, then you practise" : "First you practise";
  return `${first} with ${plural(n, "prompt")}, and are told after each how you did.`;
}

/** The test: how many prompts, how long each, in how many parts. */
function test(spec: CalibrationSpec): string {
  const count = spec.blocks * spec.prompts.length;
  const parts = spec.refresher && spec.blocks > 1 ? ` in ${spec.blocks} parts with a short break between them` : "";
  return `The test: ${count} prompts, ${spec.timeLimit} seconds each${parts}, without feedback.`;
}

/** What happens below the proficiency criterion. */
function attempts(spec: CalibrationSpec): string | null {
  const criterion = criterionOf(spec);
  const max = maxAttempts(spec);
  if (criterion === null || max <= 1) return null;
  const percent = Math.round(criterion * 100);
  return `If fewer than ${percent}% of your test answers are right, you practise and take the test again (at most ${plural(max, "time")} in all).`;
}

/** What the prompts ask, the practice, the test and its repeats, the keys, and the device's state. */
export function CalibrationIntro({ spec, pad }: { spec: CalibrationSpec; pad?: PadState | undefined }) {
  const device = padDevice(spec);
  const text = [task(spec), practice(spec), test(spec), attempts(spec)].filter((s): s is string => s !== null).join(" ");
  return (
    <div className="calibration-intro" data-testid="calibration-intro">
      <p className="calibration-explanation">{text}</p>
      <KeyLegend choices={spec.choices} labels={spec.labels} keys={spec.keys} how={device ? (phi) => howTo(device, phi) : undefined} />
      {device !== null && pad !== undefined ? (
        <p className="calibration-device-status" data-testid="calibration-device-status" data-state={pad.kind} role="status">
          {pad.kind === "connected" ? "Your device is connected." : STATUS_TEXT[pad.kind]}
        </p>
      ) : null}
    </div>
  );
}
