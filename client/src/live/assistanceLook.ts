/**
 * How the robot's assistance looks in every world and in the panel: one colour for what the
 * robot does (the alpha meter, the mark round the inferred goal g*), so the picture and the
 * panel read together.
 */
import { inferenceCertainty, type ShownAssistance } from "./assistance";

/** The autonomous agent's colour elsewhere on the platform, apart from the goals' green and the modes' colours. */
export const ASSISTANCE_COLOUR = "#8a4fbf";

/** Even a belief no better than chance shows a faint mark: the robot does assist towards g*. */
const MIN_OPACITY = 0.15;
const MAX_OPACITY = 0.9;

/** The mark's opacity: from faint at a uniform belief to strong when p(g*) is near 1. */
export function inferredGoalOpacity(assistance: ShownAssistance): number {
  return MIN_OPACITY + (MAX_OPACITY - MIN_OPACITY) * inferenceCertainty(assistance);
}
