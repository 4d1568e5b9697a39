import type { SpecOf } from "../../api/types";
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

/** Until the live renderer lands, every active type renders the placeholder. */
export const activeStimuli: { [K in ActiveType]: StimulusComponent<SpecOf<K>> } = {
  "grid-world": ActivePlaceholder,
  "grid-world-modes": ActivePlaceholder,
  "grid-world-se2-modes": ActivePlaceholder,
  "continuous-world": ActivePlaceholder,
  "continuous-world-dynamic": ActivePlaceholder,
  "robot-arm": ActivePlaceholder,
  "point-robot-modes": ActivePlaceholder,
};

export { ActivePlaceholder };
