import { type RefObject, useEffect, useState } from "react";
import type { AssistanceFeed } from "./assistanceFeed";
import type { SnapshotBuffer } from "./interpolate";
import type { LatencyTracker } from "./latency";
import type { Painter, PainterKind, WorldRenderer } from "./renderer";
import { drawTurnFrame } from "./turnFrame";
import { turnColour } from "./turnLook";
import type { WorldView } from "./view";

export interface DrawLoopSetup<Scene, Snap> {
  /** The welcomed world's scene (null: nothing to draw yet); a new scene starts a new loop. */
  scene: Scene | null;
  /** The newest scene, as the welcome sets it (the draw loop reads it every frame). */
  worldRef: RefObject<{ scene: Scene } | null>;
  renderer: WorldRenderer<Scene, Snap>;
  canvasRef: RefObject<HTMLCanvasElement | null>;
  /** The canvas's container: its `data-turn` says whose turn it is (chapter 6). */
  wrapRef: RefObject<HTMLElement | null>;
  viewRef: RefObject<WorldView | null>;
  buffer: SnapshotBuffer<Snap>;
  latency: LatencyTracker;
  assistance: AssistanceFeed;
  /** Called at the end of every frame with its time (`performance.now()`). */
  onFrame: (now: number) => void;
}

/**
 * `useDrawLoop`: draws the world on every animation frame while `scene` is set, between the
 * buffer's two snapshots around the interpolation delay. Owns the requestAnimationFrame loop
 * (cancelled on unmount or a new scene), the renderer's own painter (WebGL) once it has loaded,
 * with the 2-D `draw` until then and whenever the painter fails, the turn's boundary, the
 * canvas's spoken description (twice a second) and the latency tracker's frames. Returns what
 * paints the canvas.
 */
export function useDrawLoop<Scene, Snap>(setup: DrawLoopSetup<Scene, Snap>): PainterKind {
  const [paintedWith, setPaintedWith] = useState<PainterKind>("canvas2d");
  const { scene, worldRef, renderer, canvasRef, wrapRef, viewRef, buffer, latency, assistance, onFrame } = setup;

  useEffect(() => {
    if (scene === null) return;
    const canvas = canvasRef.current;
    const ctx = canvas?.getContext("2d") ?? null;
    if (!canvas || !ctx) return;
    let frame = 0;
    let lastDescribed = 0;
    let lastDpr = window.devicePixelRatio || 1;
    // The renderer's own painter (WebGL) once it has loaded; `draw` on the 2-D context until then, and without one.
    let painter: Painter<Scene, Snap> | null = null;
    let stopped = false;
    setPaintedWith("canvas2d");
    renderer.painter?.(ctx, scene).then(
      (made) => {
        if (stopped) made?.dispose();
        else if (made) {
          painter = made;
          setPaintedWith(made.kind);
        }
      },
      (error: unknown) => console.warn("live trial: the renderer's painter failed to load; drawing in 2-D", error),
    );
    const draw = () => {
      frame = requestAnimationFrame(draw);
      const now = performance.now();
      const view = viewRef.current;
      const state = worldRef.current;
      const sample = buffer.sample(now);
      if (!view || !state || !sample) return;
      if ((window.devicePixelRatio || 1) !== lastDpr) {
        lastDpr = window.devicePixelRatio || 1;
        window.dispatchEvent(new Event("resize"));
      }
      try {
        const picture = {
          scene: state.scene,
          prev: sample.prev.snapshot,
          next: sample.next.snapshot,
          alpha: sample.alpha,
          view,
          assistance: assistance.latest(),
        };
        if (painter && !painter.paint(picture)) {
          painter.dispose();
          painter = null;
          setPaintedWith("canvas2d");
        }
        if (!painter) renderer.draw(ctx, picture);
        const turn = assistance.turn();
        if (turn) {
          drawTurnFrame(ctx, turnColour(turn), view.dpr);
          const wrap = wrapRef.current;
          if (wrap && wrap.dataset.turn !== turn.turn) wrap.dataset.turn = turn.turn;
        }
      } catch (error) {
        console.error("live trial: drawing failed", error);
      }
      latency.frame(sample.next.ack, sample.alpha >= 1 ? sample.next.ack : sample.prev.ack, performance.now());
      if (now - lastDescribed > 500) {
        lastDescribed = now;
        canvas.setAttribute("aria-label", renderer.describe(state.scene, sample.next.snapshot));
      }
      onFrame(now);
    };
    frame = requestAnimationFrame(draw);
    return () => {
      stopped = true;
      cancelAnimationFrame(frame);
      painter?.dispose();
      painter = null;
    };
  }, [scene, renderer, canvasRef, wrapRef, viewRef, worldRef, buffer, latency, assistance, onFrame]);

  return paintedWith;
}
