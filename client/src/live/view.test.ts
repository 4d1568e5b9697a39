import { describe, expect, it } from "vitest";
import { canvasSize, WorldView, type WorldBounds } from "./view";

const grid: WorldBounds = { x0: 0, y0: 0, width: 10, height: 5, yUp: false };
const metres: WorldBounds = { x0: -0.1, y0: -0.1, width: 1.2, height: 1.2, yUp: true };

describe("canvasSize", () => {
  it("takes the container's width and the world's aspect ratio", () => {
    expect(canvasSize(grid, 800, 1000)).toEqual({ width: 800, height: 400 });
  });
  it("shrinks both sides when the height would be too tall", () => {
    expect(canvasSize(metres, 900, 600)).toEqual({ width: 600, height: 600 });
  });
});

describe("WorldView", () => {
  it("maps cells with y down, the same picture at every size", () => {
    for (const width of [400, 800, 1600]) {
      const size = canvasSize(grid, width, 10_000);
      const view = new WorldView(grid, size, 2);
      expect(view.toCss(0, 0)).toEqual([0, 0]);
      const [px, py] = view.toCss(5, 2.5);
      expect(px / size.width).toBeCloseTo(0.5, 9);
      expect(py / size.height).toBeCloseTo(0.5, 9);
    }
  });

  it("flips y for metre worlds (y up) and round-trips", () => {
    const view = new WorldView(metres, { width: 600, height: 600 }, 1);
    const [, top] = view.toCss(0, 1.1);
    const [, bottom] = view.toCss(0, -0.1);
    expect(top).toBeCloseTo(0, 9);
    expect(bottom).toBeCloseTo(600, 9);
    const [x, y] = view.toWorld(...view.toCss(0.3, 0.7));
    expect(x).toBeCloseTo(0.3, 9);
    expect(y).toBeCloseTo(0.7, 9);
    expect(view.px(0.12)).toBeCloseTo(60, 9);
  });

  it("centres a world whose aspect ratio differs from the canvas", () => {
    const view = new WorldView(grid, { width: 1000, height: 1000 }, 1);
    expect(view.scale).toBe(100);
    expect(view.toCss(0, 0)).toEqual([0, 250]);
  });

  it("gives a canvas matrix that agrees with toCss in device pixels", () => {
    for (const bounds of [grid, metres]) {
      const dpr = 1.5;
      const view = new WorldView(bounds, { width: 640, height: 480 }, dpr);
      const [a, b, c, d, e, f] = view.worldMatrix();
      for (const [x, y] of [
        [0.2, 0.4],
        [3, 1],
      ] as const) {
        const [px, py] = view.toCss(x, y);
        expect(a * x + c * y + e).toBeCloseTo(px * dpr, 9);
        expect(b * x + d * y + f).toBeCloseTo(py * dpr, 9);
      }
    }
  });
});
