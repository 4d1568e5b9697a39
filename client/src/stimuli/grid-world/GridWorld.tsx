import { liveStimulus } from "../../live/LiveTrial";
import { gridRenderer } from "./gridRenderer";

/** `grid-world`: a live trial drawn by the grid renderer. */
export const GridWorld = liveStimulus(gridRenderer);
