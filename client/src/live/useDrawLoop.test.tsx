// @vitest-environment jsdom
import { act, cleanup, renderHook } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { AssistanceFeed } from "./assistanceFeed";
import { SnapshotBuffer } from "./interpolate";
import { LatencyTracker } from "./latency";
import type { Painter, WorldRenderer } from "./renderer";
import { useDrawLoop } from "./useDrawLoop";
import { WorldView } from "./view";

type Scene = { name: string };
type Snap = { x: number };

/** Animation frames run by hand: `step()` runs the frames requested so far. */
let frames: Map<number, FrameRequestCallback>;
function step() {
  const due = [...frames.values()];
  frames.clear();
  for (const callback of due) callback(performance.now());
}

beforeEach(() => {
  frames = new Map();
  let next = 1;
  vi.stubGlobal("requestAnimationFrame", (callback: FrameRequestCallback) => {
    frames.set(next, callback);
    return next++;
  });
  vi.stubGlobal("cancelAnimationFrame", (handle: number) => frames.delete(handle));
});
afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

function setup(painter?: () => Promise<Painter<Scene, Snap> | null>) {
  const scene: Scene = { name: "a world" };
  const canvas = document.createElement("canvas");
  const ctx = {} as CanvasRenderingContext2D;
  canvas.getContext = (() => ctx) as never;
  const bounds = { x0: 0, y0: 0, width: 1, height: 1, yUp: true };
  const renderer: WorldRenderer<Scene, Snap> = {
    scene: () => scene,
    snapshot: () => ({ x: 0 }),
    bounds: () => bounds,
    draw: vi.fn(),
    describe: (_scene, snap) => `the robot at ${snap.x}`,
    ...(painter ? { painter } : {}),
  };
  const buffer = new SnapshotBuffer<Snap>(1 / 60);
  buffer.push({ t: 0, tick: 0, ack: 3, snapshot: { x: 1 }, arrivedAt: performance.now() });
  const latency = new LatencyTracker();
  const frame = vi.spyOn(latency, "frame");
  const onFrame = vi.fn();
  const setupOf = (current: Scene | null) => ({
    scene: current,
    worldRef: { current: current ? { scene: current } : null },
    renderer,
    canvasRef: { current: canvas },
    wrapRef: { current: document.createElement("div") },
    viewRef: { current: new WorldView(bounds, { width: 100, height: 100 }) },
    buffer,
    latency,
    assistance: new AssistanceFeed({ request: () => 0, cancel: () => undefined }),
    onFrame,
  });
  return { scene, canvas, ctx, renderer, frame, onFrame, setupOf };
}

describe("useDrawLoop", () => {
  it("draws nothing and asks for no frames before the welcome's scene", () => {
    const { setupOf, renderer } = setup();
    renderHook(() => useDrawLoop(setupOf(null)));
    expect(frames.size).toBe(0);
    expect(renderer.draw).not.toHaveBeenCalled();
  });

  it("draws on every animation frame, and stops when the trial goes", () => {
    const { setupOf, renderer, ctx, canvas, frame, onFrame, scene } = setup();
    const fixed = setupOf(scene);
    const { result, unmount } = renderHook(() => useDrawLoop(fixed));
    expect(result.current).toBe("canvas2d");
    expect(frames.size).toBe(1);
    step();
    expect(renderer.draw).toHaveBeenCalledTimes(1);
    expect(renderer.draw).toHaveBeenCalledWith(ctx, expect.objectContaining({ scene, prev: { x: 1 }, next: { x: 1 }, alpha: 1 }));
    expect(frame).toHaveBeenCalledWith(3, 3, expect.any(Number));
    expect(onFrame).toHaveBeenCalledTimes(1);
    expect(canvas.getAttribute("aria-label")).toBe("the robot at 1");
    step();
    step();
    expect(renderer.draw).toHaveBeenCalledTimes(3);
    expect(frames.size).toBe(1); // one frame asked for at a time

    unmount();
    expect(frames.size).toBe(0);
    step();
    expect(renderer.draw).toHaveBeenCalledTimes(3);
    expect(onFrame).toHaveBeenCalledTimes(3);
  });

  it("keeps one loop across re-renders and starts a new one for a new scene", () => {
    const { setupOf, renderer, scene } = setup();
    const fixed = setupOf(scene);
    const { rerender } = renderHook(({ s }) => useDrawLoop(s), { initialProps: { s: fixed } });
    rerender({ s: { ...fixed } });
    expect(frames.size).toBe(1);
    step();
    expect(renderer.draw).toHaveBeenCalledTimes(1);
    const other = { name: "another world" };
    rerender({ s: { ...fixed, scene: other, worldRef: { current: { scene: other } } } });
    expect(frames.size).toBe(1); // the old loop's frame was cancelled
    step();
    expect(renderer.draw).toHaveBeenLastCalledWith(expect.anything(), expect.objectContaining({ scene: other }));
  });

  it("paints with the renderer's painter once loaded, goes back to 2-D when it fails, and disposes of it", async () => {
    const painter = { kind: "webgl" as const, paint: vi.fn(() => true), dispose: vi.fn() };
    const { setupOf, renderer, scene } = setup(() => Promise.resolve(painter));
    const fixed = setupOf(scene);
    const { result, unmount } = renderHook(() => useDrawLoop(fixed));
    await act(async () => undefined);
    expect(result.current).toBe("webgl");
    step();
    expect(painter.paint).toHaveBeenCalledTimes(1);
    expect(renderer.draw).not.toHaveBeenCalled();

    painter.paint.mockReturnValue(false); // a lost context
    act(() => step());
    expect(painter.dispose).toHaveBeenCalledTimes(1);
    expect(renderer.draw).toHaveBeenCalledTimes(1);
    expect(result.current).toBe("canvas2d");
    unmount();
    expect(painter.dispose).toHaveBeenCalledTimes(1);
  });

  it("disposes of the painter when the trial goes, also of one that loads after that", async () => {
    const painter = { kind: "webgl" as const, paint: vi.fn(() => true), dispose: vi.fn() };
    const first = setup(() => Promise.resolve(painter));
    const firstSetup = first.setupOf(first.scene);
    const mounted = renderHook(() => useDrawLoop(firstSetup));
    await act(async () => undefined);
    mounted.unmount();
    expect(painter.dispose).toHaveBeenCalledTimes(1);

    let load: (made: Painter<{ name: string }, { x: number }>) => void = () => undefined;
    const late = { kind: "webgl" as const, paint: vi.fn(() => true), dispose: vi.fn() };
    const second = setup(() => new Promise((resolve) => (load = resolve)));
    const secondSetup = second.setupOf(second.scene);
    const gone = renderHook(() => useDrawLoop(secondSetup));
    gone.unmount();
    await act(async () => load(late));
    expect(late.dispose).toHaveBeenCalledTimes(1);
    expect(late.paint).not.toHaveBeenCalled();
  });
});
