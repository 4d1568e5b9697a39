import { liveStimulus } from "../../live/LiveTrial";
import { planarArmRenderer } from "./planarArmRenderer";

/** `robot-arm`: RemoteHRI's planar arm, live. */
export const RobotArm = liveStimulus(planarArmRenderer);
