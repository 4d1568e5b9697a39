import { liveStimulus } from "../../live/LiveTrial";
import { gridRenderer } from "../grid-world/gridRenderer";

/** `grid-world-modes`: the grid renderer; the scene's `modes` make it show the control mode. */
export const GridWorldModes = liveStimulus(gridRenderer);
