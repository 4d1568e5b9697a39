/**
 * From the simulation's frame to three.js's. The simulation has z up (x forward, y left);
 * three.js has y up. Every object of the 6-DoF view hangs under one group whose matrix is
 * `SIM_TO_THREE`, so meshes are built and placed in simulation coordinates (metres, z up) by
 * the matrices below, and only the camera is placed in three.js's world (with `toThree`).
 * All functions write into `out` so a frame allocates nothing.
 */
import { Matrix4, Quaternion, Vector3 } from "three";
import type { Quat, Vec3 } from "./camera";

/** A quarter turn about x: simulation (x, y, z) -> three.js (x, z, -y). */
export const SIM_TO_THREE: Readonly<Matrix4> = new Matrix4().set(1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1);

const UNIT_SCALE = new Vector3(1, 1, 1);
const LOCAL_Z = new Vector3(0, 0, 1);
const position = new Vector3();
const rotation = new Quaternion();
const direction = new Vector3();
const size = new Vector3();

/** A simulation point in three.js's world. */
export function toThree(v: Vec3, out: Vector3): Vector3 {
  return out.set(v[0], v[2], -v[1]);
}

/** The simulation's quaternion [w, x, y, z] as three.js's (x, y, z, w), same frame. */
export function quaternionOf(q: Quat, out: Quaternion): Quaternion {
  return out.set(q[1], q[2], q[3], q[0]);
}

/** A frame at `p` turned by `q` (simulation coordinates). */
export function poseMatrix(p: Vec3, q: Quat, out: Matrix4): Matrix4 {
  return out.compose(position.set(p[0], p[1], p[2]), quaternionOf(q, rotation), UNIT_SCALE);
}

/** The same pose in three.js's world: `SIM_TO_THREE` times `poseMatrix`. */
export function threePoseMatrix(p: Vec3, q: Quat, out: Matrix4): Matrix4 {
  return poseMatrix(p, q, out).premultiply(SIM_TO_THREE);
}

/**
 * The matrix that lays the unit rod (radius 1 round local z, from z = 0 to z = 1) from `a`
 * to `b` with `radius`; returns the rod's length (0: nothing to draw).
 */
export function segmentMatrix(a: Vec3, b: Vec3, radius: number, out: Matrix4): number {
  direction.set(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  const length = direction.length();
  if (length > 1e-9) rotation.setFromUnitVectors(LOCAL_Z, direction.divideScalar(length));
  else rotation.identity();
  out.compose(position.set(a[0], a[1], a[2]), rotation, size.set(radius, radius, length));
  return length;
}

/** A box or cylinder of outer dimensions `dims` centred on `centre`, upright (unit shape: edge/diameter 1). */
export function uprightMatrix(centre: Vec3, dims: Vec3, out: Matrix4): Matrix4 {
  return out.compose(position.set(centre[0], centre[1], centre[2]), rotation.identity(), size.set(dims[0], dims[1], dims[2]));
}
