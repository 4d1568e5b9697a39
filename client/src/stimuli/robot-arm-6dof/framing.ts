/**
 * The fixed view of the 6-DoF arm, derived from the scene's workspace box alone: where the
 * camera stands, the image-plane rectangle that holds the table and the box (the canvas's
 * aspect ratio), and the perspective frustum that puts that rectangle on the canvas. The
 * picture scales with the canvas and never depends on the participant's screen.
 */
import type { WorldBounds, WorldView } from "../../live/view";
import { orbitCamera, type Camera, type Vec3 } from "./camera";

export interface Workspace {
  min: Vec3;
  max: Vec3;
}

/** In front of the robot's right side, a little above: +x to the right, +y away, z up. */
export const VIEW_AZIMUTH_DEG = 18;
export const VIEW_ELEVATION_DEG = 24;
/** Eye distance per metre of the workspace's largest extent (the default 1.2 m box: 2.1 m). */
export const DISTANCE_PER_EXTENT = 1.75;
/** The camera aims this far (per metre of extent) beyond the box centre, where the objects are. */
const FORWARD_AIM_PER_EXTENT = 0.04;
/** The aim point's height, as a fraction of the box's top (the table is at z = 0). */
const AIM_HEIGHT_FRACTION = 0.31;
/** Room round the projected box, as a fraction of its larger side. */
const MARGIN_FRACTION = 0.03;

/** The largest of the box's width, depth and height above the table (m). */
export function workspaceExtent({ min, max }: Workspace): number {
  return Math.max(max[0] - min[0], max[1] - min[1], max[2]);
}

export function workspaceCamera(workspace: Workspace): Camera {
  const { min, max } = workspace;
  const extent = workspaceExtent(workspace);
  const target: Vec3 = [(min[0] + max[0]) / 2 + FORWARD_AIM_PER_EXTENT * extent, (min[1] + max[1]) / 2, AIM_HEIGHT_FRACTION * max[2]];
  return orbitCamera(target, DISTANCE_PER_EXTENT * extent, VIEW_AZIMUTH_DEG, VIEW_ELEVATION_DEG);
}

/** The image-plane rectangle round the box from the table (z = 0) to its top, with a margin. */
export function workspaceImageBounds(camera: Camera, { min, max }: Workspace): WorldBounds {
  let x0 = Infinity;
  let x1 = -Infinity;
  let y0 = Infinity;
  let y1 = -Infinity;
  for (const x of [min[0], max[0]]) {
    for (const y of [min[1], max[1]]) {
      for (const z of [0, max[2]]) {
        const p = camera.project([x, y, z]);
        x0 = Math.min(x0, p.x);
        x1 = Math.max(x1, p.x);
        y0 = Math.min(y0, p.y);
        y1 = Math.max(y1, p.y);
      }
    }
  }
  const m = MARGIN_FRACTION * Math.max(x1 - x0, y1 - y0);
  return { x0: x0 - m, y0: y0 - m, width: x1 - x0 + 2 * m, height: y1 - y0 + 2 * m, yUp: true };
}

export interface Frustum {
  left: number;
  right: number;
  top: number;
  bottom: number;
  near: number;
  far: number;
}

/**
 * The off-centre perspective frustum whose near plane shows exactly what `view` puts on the
 * canvas (image-plane units are focal lengths, so the near-plane edges are `near` times the
 * canvas edges in image-plane units), letterboxing included.
 */
export function frustumFor(view: WorldView, near: number, far: number): Frustum {
  const [left, top] = view.toWorld(0, 0);
  const [right, bottom] = view.toWorld(view.size.width, view.size.height);
  return { left: near * left, right: near * right, top: near * top, bottom: near * bottom, near, far };
}
