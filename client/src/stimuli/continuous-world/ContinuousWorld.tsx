import { liveStimulus } from "../../live/LiveTrial";
import { diffDriveRenderer } from "./diffDriveRenderer";

/** `continuous-world`: kinematic differential drive, live. */
export const ContinuousWorld = liveStimulus(diffDriveRenderer);
