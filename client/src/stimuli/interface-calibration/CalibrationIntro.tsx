import { KeyLegend } from "./KeyLegend";
import type { CalibrationSpec } from "./spec";

const DEVICE_NAMES: Readonly<Record<CalibrationSpec["device"], string>> = {
  "sip-and-puff": "sip-and-puff",
  "head-array": "head array",
};

export function deviceName(spec: CalibrationSpec): string {
  return DEVICE_NAMES[spec.device];
}

function explanation(spec: CalibrationSpec): string {
  const count = spec.blocks * spec.prompts.length;
  const time = `${count} prompts, ${spec.timeLimit} seconds each`;
  if (spec.protocol === "internal-model") {
    return `Each prompt names something the robot should do: choose the ${deviceName(spec)} input you think does it (click it or press its key). ${time}.`;
  }
  return `Each prompt names a ${deviceName(spec)} input: produce it as quickly as you can with its key. ${time}.`;
}

/** What the prompts ask, how long each lasts, and the keys of the device. */
export function CalibrationIntro({ spec }: { spec: CalibrationSpec }) {
  return (
    <div className="calibration-intro" data-testid="calibration-intro">
      <p className="calibration-explanation">{explanation(spec)}</p>
      <KeyLegend choices={spec.choices} labels={spec.labels} keys={spec.keys} />
    </div>
  );
}
