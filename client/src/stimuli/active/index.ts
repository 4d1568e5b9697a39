import type { SpecOf } from "../../api/types";
import { ContinuousWorld } from "../continuous-world/ContinuousWorld";
import { ContinuousWorldDynamic } from "../continuous-world-dynamic/ContinuousWorldDynamic";
import { GridWorld } from "../grid-world/GridWorld";
import { GridWorldModes } from "../grid-world-modes/GridWorldModes";
import { GridWorldSE2Modes } from "../grid-world-se2-modes/GridWorldSE2Modes";
import { PointRobotModes } from "../point-robot-modes/PointRobotModes";
import { RobotArm } from "../robot-arm/RobotArm";
import { RobotArm6Dof } from "../robot-arm-6dof/RobotArm6Dof";
import type { StimulusComponent } from "../types";
import { ActivePlaceholder } from "../../components/ActivePlaceholder";

/** The active (live, websocket-driven) stimulus types. */
export const ACTIVE_TYPES = [
  "grid-world",
  "grid-world-modes",
  "grid-world-se2-modes",
  "continuous-world",
  "continuous-world-dynamic",
  "robot-arm",
  "robot-arm-6dof",
  "point-robot-modes",
] as const;

export type ActiveType = (typeof ACTIVE_TYPES)[number];

/** stimulusType -> its live renderer. */
export const activeStimuli: { [K in ActiveType]: StimulusComponent<SpecOf<K>> } = {
  "grid-world": GridWorld,
  "grid-world-modes": GridWorldModes,
  "grid-world-se2-modes": GridWorldSE2Modes,
  "continuous-world": ContinuousWorld,
  "continuous-world-dynamic": ContinuousWorldDynamic,
  "robot-arm": RobotArm,
  "robot-arm-6dof": RobotArm6Dof,
  "point-robot-modes": PointRobotModes,
};

export { ActivePlaceholder };
