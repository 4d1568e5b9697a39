/**
 * A small perspective camera for the 6-DoF arm: world points (m; z up) -> image-plane points
 * (y up) with their depth, and quaternion helpers. The 2-D drawing projects with it; the
 * WebGL view uses the same eye, target and image-plane frame, so both frame the workspace
 * alike.
 */

export type Vec3 = [number, number, number];
/** A unit quaternion [w, x, y, z]. */
export type Quat = [number, number, number, number];

export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a: Vec3, k: number): Vec3 => [a[0] * k, a[1] * k, a[2] * k];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
export const normalise = (a: Vec3): Vec3 => {
  const n = norm(a);
  return n > 0 ? scale(a, 1 / n) : [0, 0, 0];
};
export const lerp3 = (a: Vec3, b: Vec3, t: number): Vec3 => [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t];

/** `v` turned by the unit quaternion `q`. */
export function rotate(q: Quat, v: Vec3): Vec3 {
  const [w, x, y, z] = q;
  const u: Vec3 = [x, y, z];
  const t = scale(cross(u, v), 2);
  return add(add(v, scale(t, w)), cross(u, t));
}

/** The local x, y and z axes of a frame turned by `q`, in world coordinates. */
export function axes(q: Quat): [Vec3, Vec3, Vec3] {
  return [rotate(q, [1, 0, 0]), rotate(q, [0, 1, 0]), rotate(q, [0, 0, 1])];
}

/** Normalised linear interpolation along the shorter arc (good enough between two ticks), into `out`. */
export function nlerp(a: Quat, b: Quat, t: number, out: Quat = [1, 0, 0, 0]): Quat {
  const sign = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0 ? -1 : 1;
  const w = a[0] + (sign * b[0] - a[0]) * t;
  const x = a[1] + (sign * b[1] - a[1]) * t;
  const y = a[2] + (sign * b[2] - a[2]) * t;
  const z = a[3] + (sign * b[3] - a[3]) * t;
  const n = Math.hypot(w, x, y, z);
  if (n > 0) {
    out[0] = w / n;
    out[1] = x / n;
    out[2] = y / n;
    out[3] = z / n;
  } else {
    out[0] = b[0];
    out[1] = b[1];
    out[2] = b[2];
    out[3] = b[3];
  }
  return out;
}

/** Linear interpolation of two points, into `out`. */
export function lerp3Into(a: Vec3, b: Vec3, t: number, out: Vec3): Vec3 {
  out[0] = a[0] + (b[0] - a[0]) * t;
  out[1] = a[1] + (b[1] - a[1]) * t;
  out[2] = a[2] + (b[2] - a[2]) * t;
  return out;
}

export interface Projected {
  /** Image-plane coordinates (y up), in units of the focal length. */
  x: number;
  y: number;
  /** Distance along the viewing direction (m); larger is farther. */
  depth: number;
  /** Image-plane units per metre at this depth. */
  scale: number;
}

export class Camera {
  readonly forward: Vec3;
  readonly right: Vec3;
  readonly up: Vec3;

  constructor(
    readonly eye: Vec3,
    readonly target: Vec3,
    readonly focal = 1,
  ) {
    this.forward = normalise(sub(target, eye));
    this.right = normalise(cross(this.forward, [0, 0, 1]));
    this.up = cross(this.right, this.forward);
  }

  project(p: Vec3): Projected {
    const v = sub(p, this.eye);
    const depth = Math.max(1e-6, dot(v, this.forward));
    const k = this.focal / depth;
    return { x: dot(v, this.right) * k, y: dot(v, this.up) * k, depth, scale: k };
  }

  /** Whether a face with outward `normal` through `point` faces the camera. */
  facing(point: Vec3, normal: Vec3): boolean {
    return dot(normal, sub(this.eye, point)) > 0;
  }
}

/**
 * A camera on a sphere round `target`: `azimuthDeg` 0 looks along +y (from the -y side,
 * so +x is to the right on screen), positive swings the eye towards -x; `elevationDeg`
 * above the horizon.
 */
export function orbitCamera(target: Vec3, distance: number, azimuthDeg: number, elevationDeg: number): Camera {
  const az = (azimuthDeg * Math.PI) / 180;
  const el = (elevationDeg * Math.PI) / 180;
  const eye: Vec3 = [
    target[0] - distance * Math.sin(az) * Math.cos(el),
    target[1] - distance * Math.cos(az) * Math.cos(el),
    target[2] + distance * Math.sin(el),
  ];
  return new Camera(eye, target);
}
