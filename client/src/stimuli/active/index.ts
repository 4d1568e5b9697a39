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
] as const;

/** Until the live renderer lands, every active type renders the placeholder. */
export const activeStimuli: Record<(typeof ACTIVE_TYPES)[number], StimulusComponent> = {
  "grid-world": ActivePlaceholder,
  "grid-world-modes": ActivePlaceholder,
  "grid-world-se2-modes": ActivePlaceholder,
  "continuous-world": ActivePlaceholder,
  "continuous-world-dynamic": ActivePlaceholder,
  "robot-arm": ActivePlaceholder,
};

export { ActivePlaceholder };
