import { liveStimulus } from "../../live/LiveTrial";
import { arm6Renderer } from "./arm6Renderer";

/** `robot-arm-6dof`: the 6-DoF arm in perspective on a 2-D canvas, live. */
export const RobotArm6Dof = liveStimulus(arm6Renderer);
