import { liveStimulus } from "../../live/LiveTrial";
import { pointRobotRenderer } from "./pointRobotRenderer";

/** `point-robot-modes`: the mode-switching point robot, live. */
export const PointRobotModes = liveStimulus(pointRobotRenderer);
