/**
 * The halo round the inferred goal's object in the 6-DoF view (both painters): a flat ring
 * round the object at the height of its centre, where the fingertips must go, in metres so
 * that it scales with the picture. It is drawn in two halves: the half towards the camera in
 * front of the object, the other behind it (the 2-D drawing sorts by depth, and the WebGL
 * view's see-through objects are drawn in a fixed order).
 */
import type { Vec3 } from "./camera";
import type { Goal6 } from "./arm6Scene";

/** Between the object's outline (seen from above) and the ring (m). */
const HALO_GAP = 0.025;
export const HALO_WIDTH = 0.012;

export type HaloHalf = "front" | "back";

export interface Halo {
  centre: Vec3;
  inner: number;
  outer: number;
  /** Where the half `front` starts (rad about z from +x); each half spans pi. */
  frontStart: number;
}

/** The halo of `goal` seen from `eye`. */
export function haloOf(goal: Goal6, eye: Vec3): Halo {
  const [sx, sy] = goal.size;
  const outline = goal.shape === "box" ? Math.hypot(sx, sy) / 2 : Math.max(sx, sy) / 2;
  const inner = outline + HALO_GAP;
  const towardsEye = Math.atan2(eye[1] - goal.position[1], eye[0] - goal.position[0]);
  return { centre: goal.position, inner, outer: inner + HALO_WIDTH, frontStart: towardsEye - Math.PI / 2 };
}

/** Where half `half` starts (rad about z from +x). */
export function halfStart(halo: Halo, half: HaloHalf): number {
  return half === "front" ? halo.frontStart : halo.frontStart + Math.PI;
}

/** The point of the halo's plane at `radius` and angle `angle` about its centre. */
export function haloPoint(halo: Halo, radius: number, angle: number): Vec3 {
  const [cx, cy, cz] = halo.centre;
  return [cx + radius * Math.cos(angle), cy + radius * Math.sin(angle), cz];
}

/** The outline of half `half`: along the outer edge, back along the inner one (`segments` per edge). */
export function halfOutline(halo: Halo, half: HaloHalf, segments = 24): Vec3[] {
  const start = halfStart(halo, half);
  const points: Vec3[] = [];
  for (let i = 0; i <= segments; i += 1) points.push(haloPoint(halo, halo.outer, start + (Math.PI * i) / segments));
  for (let i = segments; i >= 0; i -= 1) points.push(haloPoint(halo, halo.inner, start + (Math.PI * i) / segments));
  return points;
}

/** The point of half `half` nearest to (front) or farthest from (back) the eye: its depth orders it among the object's faces. */
export function halfExtreme(halo: Halo, half: HaloHalf): Vec3 {
  return haloPoint(halo, halo.outer, halfStart(halo, half) + Math.PI / 2);
}
