/**
 * Colours and sizes (m) of the 6-DoF picture, shared by the WebGL view and the 2-D fallback
 * so that both show the same things the same way.
 */
import type { Vec3 } from "./camera";

export const TABLE_COLOUR = "#eef0f3";
export const GRID_COLOUR = "#c9ced6";
/** Grid spacing on the table (m). */
export const GRID_STEP = 0.1;

/** Where the grid lines run: the multiples of `step` from `from` to `to` (inclusive, with slack for rounding). */
export function gridLines(from: number, to: number, step: number): number[] {
  const out: number[] = [];
  for (let k = Math.ceil(from / step - 1e-9); k * step <= to + 1e-9; k += 1) out.push(k * step);
  return out;
}
export const WORKSPACE_EDGE_COLOUR = "#9aa3ad";
export const PEDESTAL_COLOUR = "#3d4550";
export const HAND_COLOUR = "#c8ced3";
export const SHADOW_COLOUR = "rgba(40, 48, 58, 0.16)";
/** The plumb line from the fingertips down to the table. */
export const PLUMB_COLOUR = "#0b4fb3";
export const PLUMB_OPACITY = 0.55;

/** Goal objects are see-through enough to show the ghost hand inside them. */
export const GOAL_OPACITY = 0.85;
export const GHOST_OPACITY = 0.55;
/** The mode's arrows and arcs, drawn over everything. */
export const GIZMO_OPACITY = 0.85;

/**
 * The fingers, in the hand's frame (z: the way the hand points, the fingertip point at the
 * origin): each from its root behind the palm to its tip either side of the fingertip point.
 */
export const FINGER_RADIUS = 0.009;
export function fingerTip(side: -1 | 1): Vec3 {
  return [0.028 * side, 0, 0];
}
export function fingerRoot(side: -1 | 1): Vec3 {
  return [0.04 * side, 0, -0.075];
}
/** The last link stops this far behind the fingertip point, where the fingers start. */
export const WRIST_SETBACK = 0.07;

/** The orientation triads (hand and goals): the frame's own x, y and z axes. */
export const TRIAD_COLOURS: readonly [string, string, string] = ["#d62728", "#2ca02c", "#1f4fd8"];
export const TRIAD_LENGTH = 0.06;
