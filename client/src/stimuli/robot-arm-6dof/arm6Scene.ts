/**
 * `robot-arm-6dof` (stimuli/worlds/arm_6dof.py, `Arm6Dof`): the server's scene and snapshot JSON
 * read into the renderer's types, and the pose drawn between two snapshots. Frame of the
 * JSON: metres, z up, x forward (towards the objects), y left, base on the table at the
 * origin; quaternions [w, x, y, z].
 */
import { clamp01 } from "../../live/interpolate";
import { isRecord } from "../../lib/records";
import { arr, bool, num, obj, optNum, str } from "../../live/renderer";
import type { RobotArm6DofScene, RobotArm6DofSnapshot } from "../../api/types";
import type { JsonObject } from "../../live/protocol";
import { lerp3Into, nlerp, type Camera, type Quat, type Vec3 } from "./camera";
import { workspaceCamera, type Workspace } from "./framing";

export interface Goal6 {
  name: string | null;
  /** Where the fingertips must be, and how the hand must be turned there. */
  position: Vec3;
  orientation: Quat;
  /** The object is drawn upright, centred on `position`. */
  shape: RobotArm6DofScene["goals"][number]["shape"];
  size: Vec3;
  color: string;
}

export interface Arm6Scene {
  pedestal: RobotArm6DofScene["pedestal"];
  links: { radius: number; color: string }[];
  workspace: Workspace;
  goals: Goal6[];
  /** How close (m) the fingertips must come to a goal's position. */
  positionThreshold: number;
  modes: RobotArm6DofScene["modes"];
  modeActions: string[];
  restrict: boolean;
  timeLimit: number | null;
  camera: Camera;
}

export interface Arm6Snap {
  /** Body frame origins, base first. */
  joints: Vec3[];
  hand: RobotArm6DofSnapshot["hand"];
  mode: number;
  modeAxes: string[];
  /** Per goal: position error (m), orientation error (rad). */
  errors: RobotArm6DofSnapshot["goal_errors"];
  inContact: boolean;
  time: number;
}

/** The arm as drawn in one frame. */
export interface Arm6Pose {
  joints: Vec3[];
  hand: Vec3;
  orientation: Quat;
}

function vec3(value: unknown): Vec3 {
  if (Array.isArray(value) && value.length >= 3 && value.slice(0, 3).every((v) => typeof v === "number"))
    return [value[0], value[1], value[2]];
  throw new Error("expected a 3-vector");
}

function quat(value: unknown): Quat {
  if (Array.isArray(value) && value.length >= 4 && value.slice(0, 4).every((v) => typeof v === "number"))
    return [value[0], value[1], value[2], value[3]];
  throw new Error("expected a quaternion");
}

const strings = (values: unknown[]) => values.filter((a): a is string => typeof a === "string");

export function parseArm6Scene(json: JsonObject): Arm6Scene {
  const ws = obj(json, "workspace");
  const pedestal = obj(json, "pedestal");
  if (!ws) throw new Error("the 6-DoF scene has no workspace");
  const workspace = { min: vec3(ws.min), max: vec3(ws.max) };
  return {
    pedestal: { height: num(pedestal, "height", 0.1), radius: num(pedestal, "radius", 0.05) },
    links: arr(json, "links").map((l) => ({ radius: num(l, "radius", 0.03), color: str(l, "color", "#8a96a0") })),
    workspace,
    goals: arr(json, "goals").map((g) => {
      const shape = str(g, "shape", "cylinder");
      return {
        name: str(g, "name") || null,
        position: vec3(isRecord(g) ? g.position : null),
        orientation: quat(isRecord(g) ? g.orientation : null),
        shape: shape === "box" || shape === "sphere" ? shape : "cylinder",
        size: isRecord(g) && Array.isArray(g.size) ? vec3(g.size) : [0.08, 0.08, 0.12],
        color: str(g, "color", "green"),
      };
    }),
    positionThreshold: num(json, "position_threshold", 0.03),
    modes: arr(json, "modes").map((m, i) => ({ name: str(m, "name", `Mode ${i + 1}`), axes: strings(arr(m, "axes")) })),
    modeActions: strings(arr(json, "mode_actions")),
    restrict: bool(json, "restrict_to_mode", true),
    timeLimit: optNum(json, "time_limit"),
    camera: workspaceCamera(workspace),
  };
}

export function parseArm6Snap(json: JsonObject): Arm6Snap {
  const hand = obj(json, "hand");
  if (!hand) throw new Error("the 6-DoF snapshot has no hand");
  return {
    joints: arr(json, "frames").map(vec3),
    hand: { position: vec3(hand.position), orientation: quat(hand.orientation) },
    mode: num(json, "mode", 0),
    modeAxes: strings(arr(json, "mode_axes")),
    errors: arr(json, "goal_errors").map((e) =>
      Array.isArray(e) && typeof e[0] === "number" && typeof e[1] === "number" ? [e[0], e[1]] : [Infinity, Infinity],
    ),
    inContact: bool(json, "in_contact"),
    time: num(json, "time", 0),
  };
}

export function emptyPose(): Arm6Pose {
  return { joints: [], hand: [0, 0, 0], orientation: [1, 0, 0, 0] };
}

/** The pose `alpha` of the way from `prev` to `next`, written into `out` (reused frame to frame). */
export function lerpPose(prev: Arm6Snap, next: Arm6Snap, alpha: number, out: Arm6Pose = emptyPose()): Arm6Pose {
  const t = clamp01(alpha);
  const n = next.joints.length;
  while (out.joints.length < n) out.joints.push([0, 0, 0]);
  out.joints.length = n;
  for (let i = 0; i < n; i += 1) {
    const b = next.joints[i] as Vec3;
    lerp3Into(prev.joints[i] ?? b, b, t, out.joints[i] as Vec3);
  }
  lerp3Into(prev.hand.position, next.hand.position, t, out.hand);
  nlerp(prev.hand.orientation, next.hand.orientation, t, out.orientation);
  return out;
}
