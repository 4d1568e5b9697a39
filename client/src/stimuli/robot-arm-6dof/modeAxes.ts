/**
 * What the active control mode moves, as drawn at the hand: a double arrow along each world
 * axis the mode translates along, a turning arc (right-hand sense) round each world axis it
 * rotates about. Shared by the WebGL view and the 2-D fallback.
 */
import { cross, normalise, type Vec3 } from "./camera";

export type ControlAxis = "x" | "y" | "z" | "roll" | "pitch" | "yaw";

export interface AxisGizmo {
  axis: ControlAxis;
  kind: "translate" | "rotate";
  /** The world axis moved along or turned about. */
  direction: Vec3;
}

export const CONTROL_AXES: readonly ControlAxis[] = ["x", "y", "z", "roll", "pitch", "yaw"];

export const AXIS_GIZMOS: Readonly<Record<ControlAxis, AxisGizmo>> = {
  x: { axis: "x", kind: "translate", direction: [1, 0, 0] },
  y: { axis: "y", kind: "translate", direction: [0, 1, 0] },
  z: { axis: "z", kind: "translate", direction: [0, 0, 1] },
  roll: { axis: "roll", kind: "rotate", direction: [1, 0, 0] },
  pitch: { axis: "pitch", kind: "rotate", direction: [0, 1, 0] },
  yaw: { axis: "yaw", kind: "rotate", direction: [0, 0, 1] },
};

/** Half the length of a translation arrow (m). */
export const ARROW_HALF_LENGTH = 0.11;
/** Radius of a turning arc (m), and how far round it goes (rad; the gap shows where it ends). */
export const ARC_RADIUS = 0.085;
export const ARC_SWEEP = 1.6 * Math.PI;

/** Whether the hand shows the gizmo of `axis` when the mode moves `modeAxes`. */
export function showsAxis(modeAxes: readonly string[], axis: ControlAxis): boolean {
  return modeAxes.includes(axis);
}

/** The gizmos of a mode's axes, in the fixed order x, y, z, roll, pitch, yaw; unknown axes are skipped. */
export function modeGizmos(modeAxes: readonly string[]): AxisGizmo[] {
  return CONTROL_AXES.filter((axis) => showsAxis(modeAxes, axis)).map((axis) => AXIS_GIZMOS[axis]);
}

/**
 * The plane of the arc round `direction`: unit `u` (where the arc starts) and `v` (a quarter
 * turn on, so the arc runs from `u` towards `v`: counter-clockwise seen from the tip of
 * `direction`, the + sense of the rotation).
 */
export function arcBasis(direction: Vec3): [Vec3, Vec3] {
  const u = normalise(cross(direction, Math.abs(direction[2]) > 0.5 ? [1, 0, 0] : [0, 0, 1]));
  return [u, cross(direction, u)];
}
