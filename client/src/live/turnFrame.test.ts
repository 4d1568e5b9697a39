import { describe, expect, it } from "vitest";
import { drawTurnFrame, TURN_FRAME_CSS_PX } from "./turnFrame";

/** A 2-D context that records the rectangles filled, in device pixels. */
function recorder(width: number, height: number) {
  const rects: { x: number; y: number; w: number; h: number; colour: string }[] = [];
  const transforms: number[][] = [];
  const ctx = {
    canvas: { width, height },
    fillStyle: "",
    globalAlpha: 0.3,
    save() {},
    restore() {},
    setTransform(...m: number[]) {
      transforms.push(m);
    },
    fillRect(x: number, y: number, w: number, h: number) {
      rects.push({ x, y, w, h, colour: String(ctx.fillStyle) });
    },
  };
  return { ctx: ctx as unknown as CanvasRenderingContext2D, rects, transforms };
}

describe("the turn's boundary", () => {
  it("frames the whole canvas, in device pixels, the same width whatever the world", () => {
    const { ctx, rects, transforms } = recorder(800, 600);
    drawTurnFrame(ctx, "#0b4fb3", 2);
    const w = TURN_FRAME_CSS_PX * 2;
    expect(transforms[0]).toEqual([1, 0, 0, 1, 0, 0]);
    expect(rects).toEqual([
      { x: 0, y: 0, w: 800, h: w, colour: "#0b4fb3" },
      { x: 0, y: 600 - w, w: 800, h: w, colour: "#0b4fb3" },
      { x: 0, y: w, w, h: 600 - 2 * w, colour: "#0b4fb3" },
      { x: 800 - w, y: w, w, h: 600 - 2 * w, colour: "#0b4fb3" },
    ]);
  });

  it("never overlaps itself on a tiny canvas", () => {
    const { ctx, rects } = recorder(12, 30);
    drawTurnFrame(ctx, "#c81e1e", 1);
    expect(rects[0]?.h).toBe(6);
    expect(rects.every((r) => r.w >= 0 && r.h >= 0)).toBe(true);
  });
});
