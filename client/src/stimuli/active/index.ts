import type { SpecOf } from "../../api/types";
import { GridWorld } from "../grid-world/GridWorld";
import { GridWorldModes } from "../grid-world-modes/GridWorldModes";
import { GridWorldSE2Modes } from "../grid-world-se2-modes/GridWorldSE2Modes";
import { PointRobotModes } from "../point-robot-modes/PointRobotModes";
import type { StimulusComponent } from "../types";
import { ActivePlaceholder } from "./ActivePlaceholder";

/** The active (live, websocket-driven) stimulus types. */
export const ACTIVE_TYPES = [
  "grid-world",
  "grid-world-modes",
  "grid-world-se2-modes",
  "continuous-world",
  "continuous-world-dynamic",
  "robot-arm",
  "point-robot-modes",
] as const;

export type ActiveType = (typeof ACTIVE_TYPES)[number];

/** stimulusType -> its live renderer (`ActivePlaceholder` where the server has no world yet). */
export const activeStimuli: { [K in ActiveType]: StimulusComponent<SpecOf<K>> } = {
  "grid-world": GridWorld,
  "grid-world-modes": GridWorldModes,
  "grid-world-se2-modes": GridWorldSE2Modes,
  "continuous-world": ActivePlaceholder,
  "continuous-world-dynamic": ActivePlaceholder,
  "robot-arm": ActivePlaceholder,
  "point-robot-modes": PointRobotModes,
};

export { ActivePlaceholder };
