import { liveStimulus } from "../../live/LiveTrial";
import { gridRenderer } from "../grid-world/gridRenderer";

/** `grid-world-se2-modes`: the grid renderer with headings (the scene's `heading_step_deg`). */
export const GridWorldSE2Modes = liveStimulus(gridRenderer);
