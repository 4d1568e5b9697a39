import { type RefObject, useLayoutEffect, useRef } from "react";
import type { WorldRenderer } from "./renderer";
import { canvasSize, WorldView } from "./view";

/** The canvas is never taller than this fraction of the window. */
const MAX_HEIGHT_FRACTION = 0.72;
/** Room kept under the canvas for the note and the legend, so both stay above the fold. */
const BELOW_CANVAS_PX = 84;
/** The smallest world drawn, however little room the viewport leaves. */
const MIN_CANVAS_PX = 240;

/**
 * `useCanvasView`: the canvas's size, the container's width at the world's aspect ratio, kept
 * up to date as the window or the container resizes. Owns the canvas's CSS and pixel size and
 * the `WorldView` (world to canvas pixels) the draw loop draws with; null before `scene`.
 */
export function useCanvasView<Scene, Snap>(
  wrapRef: RefObject<HTMLElement | null>,
  canvasRef: RefObject<HTMLCanvasElement | null>,
  scene: Scene | null,
  renderer: WorldRenderer<Scene, Snap>,
): RefObject<WorldView | null> {
  const viewRef = useRef<WorldView | null>(null);
  useLayoutEffect(() => {
    const wrap = wrapRef.current;
    const canvas = canvasRef.current;
    if (!wrap || !canvas || scene === null) return;
    const bounds = renderer.bounds(scene);
    const resize = () => {
      const dpr = window.devicePixelRatio || 1;
      // As tall as the viewport leaves below the canvas's top (at most 72% of it): the whole
      // world, its note and legend are in view without scrolling (a laptop's 1280x800).
      const top = wrap.getBoundingClientRect().top + window.scrollY;
      const room = Math.max(MIN_CANVAS_PX, window.innerHeight - top - BELOW_CANVAS_PX);
      const size = canvasSize(bounds, wrap.clientWidth, Math.min(window.innerHeight * MAX_HEIGHT_FRACTION, room));
      canvas.style.width = `${size.width}px`;
      canvas.style.height = `${size.height}px`;
      const w = Math.max(1, Math.round(size.width * dpr));
      const h = Math.max(1, Math.round(size.height * dpr));
      if (canvas.width !== w) canvas.width = w;
      if (canvas.height !== h) canvas.height = h;
      viewRef.current = new WorldView(bounds, size, dpr);
    };
    resize();
    const observer = typeof ResizeObserver === "undefined" ? null : new ResizeObserver(resize);
    observer?.observe(wrap);
    window.addEventListener("resize", resize);
    return () => {
      observer?.disconnect();
      window.removeEventListener("resize", resize);
    };
  }, [wrapRef, canvasRef, scene, renderer]);
  return viewRef;
}
