import { liveStimulus } from "../../live/LiveTrial";
import { diffDriveRenderer } from "../continuous-world/diffDriveRenderer";

/** `continuous-world-dynamic`: the differential-drive renderer (the dynamics are the server's). */
export const ContinuousWorldDynamic = liveStimulus(diffDriveRenderer);
