import type { SpecOf } from "../../api/types";

export type CalibrationSpec = SpecOf<"interface-calibration">;
