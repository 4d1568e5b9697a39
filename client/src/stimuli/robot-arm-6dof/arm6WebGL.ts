/**
 * The 6-DoF arm's WebGL painter (three.js; this module is loaded on demand). three.js renders
 * into a canvas of its own, the same size as the host's; each frame is copied onto the host's
 * 2-D canvas, and the overlays of the 2-D drawing (the objects' names, the view from above)
 * are drawn over it. So the host keeps one canvas with one context: the fallback needs no
 * second element, and the page reads the picture the same way whichever painter drew it.
 */
import { PerspectiveCamera, Vector3, WebGLRenderer } from "three";
import type { Painter } from "../../live/renderer";
import type { WorldView } from "../../live/view";
import { norm, sub } from "./camera";
import { drawGoalLabels, drawTopView } from "./arm6Canvas2d";
import { emptyPose, lerpPose, type Arm6Scene, type Arm6Snap } from "./arm6Scene";
import { Arm6SceneGraph } from "./arm6SceneGraph";
import { FrameBudget } from "./frameBudget";
import { frustumFor, type Frustum } from "./framing";
import { toThree } from "./threeFrames";

/** Near and far planes, per metre of the eye's distance to its target. */
const NEAR_PER_DISTANCE = 0.05;
const FAR_PER_DISTANCE = 4;

/** A WebGL 2 context on `canvas`, or null where there is none (no GPU and no software fallback, jsdom). */
export function webgl2Context(canvas: HTMLCanvasElement): WebGL2RenderingContext | null {
  try {
    return canvas.getContext("webgl2", {
      antialias: true,
      alpha: false,
      depth: true,
      stencil: false,
      preserveDrawingBuffer: false,
      powerPreference: "default",
    });
  } catch {
    return null;
  }
}

/** The camera of `world`'s fixed view, in three.js's world; its frustum is set per canvas size (`applyFrustum`). */
export function viewCamera(world: Arm6Scene): PerspectiveCamera {
  const camera = new PerspectiveCamera();
  toThree(world.camera.eye, camera.position);
  camera.up.set(0, 1, 0); // the simulation's z
  camera.lookAt(toThree(world.camera.target, new Vector3()));
  camera.updateMatrixWorld(true);
  return camera;
}

export function applyFrustum(camera: PerspectiveCamera, f: Frustum): void {
  camera.near = f.near;
  camera.far = f.far;
  camera.projectionMatrix.makePerspective(f.left, f.right, f.top, f.bottom, f.near, f.far);
  camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
}

/** The WebGL painter of `world` over `ctx`'s canvas, or null if WebGL is not available. */
export function createWebGLPainter(ctx: CanvasRenderingContext2D, world: Arm6Scene): Painter<Arm6Scene, Arm6Snap> | null {
  const canvas = ctx.canvas.ownerDocument.createElement("canvas");
  const gl = webgl2Context(canvas);
  if (!gl) return null;
  let renderer: WebGLRenderer;
  try {
    renderer = new WebGLRenderer({ canvas, context: gl, antialias: true });
  } catch (error) {
    console.warn("6-DoF arm: WebGL did not start; drawing in 2-D", error);
    gl.getExtension("WEBGL_lose_context")?.loseContext();
    return null;
  }
  renderer.setPixelRatio(1); // the host's canvas is already in device pixels
  renderer.shadowMap.enabled = true;

  const graph = new Arm6SceneGraph(world);
  const camera = viewCamera(world);
  const distance = norm(sub(world.camera.eye, world.camera.target));
  const pose = emptyPose();
  let lastView: WorldView | null = null;
  const budget = new FrameBudget();
  let lost = false;
  const onLost = () => {
    lost = true;
  };
  canvas.addEventListener("webglcontextlost", onLost);

  return {
    kind: "webgl",
    paint({ prev, next, alpha, view, assistance }) {
      if (lost) return false;
      const started = performance.now();
      const target = ctx.canvas;
      if (canvas.width !== target.width || canvas.height !== target.height) renderer.setSize(target.width, target.height, false);
      if (view !== lastView) {
        lastView = view;
        applyFrustum(camera, frustumFor(view, NEAR_PER_DISTANCE * distance, FAR_PER_DISTANCE * distance));
      }
      lerpPose(prev, next, alpha, pose);
      graph.update(pose, next, assistance ?? null);
      renderer.render(graph.scene, camera);
      // Copied in the same task as the render, while the drawing buffer still holds the frame.
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.drawImage(canvas, 0, 0);
      drawGoalLabels(ctx, view, world);
      drawTopView(ctx, view, world, pose);
      // Where the 2-D canvas is not on the GPU (as with a software rasteriser) the copy above
      // waits for the frame, so this is the whole frame's time.
      if (budget.record(performance.now() - started)) return true;
      console.info(`6-DoF arm: WebGL takes ${budget.median().toFixed(0)} ms a frame here; drawing in 2-D`);
      return false;
    },
    dispose() {
      canvas.removeEventListener("webglcontextlost", onLost);
      graph.dispose();
      renderer.dispose();
      renderer.forceContextLoss();
    },
  };
}
