// @vitest-environment jsdom
import { act, cleanup, render, screen, waitFor } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type { JsonObject } from "../../live/protocol";
import type { Painter } from "../../live/renderer";
import { SessionRunner } from "../../session/SessionRunner";
import { fakeApi, state, trial } from "../../test/fakeApi";
import { FakeWebSocket } from "../../test/fakeWebSocket";
import { makeSpec } from "../../test/specs";
import worlds from "../../test/worlds.json";
import { arm6Renderer } from "./arm6Renderer";
import type { Arm6Scene, Arm6Snap } from "./arm6Scene";
import { createWebGLPainter } from "./arm6WebGL";

const sample = (worlds as unknown as Record<string, { scene: JsonObject; snapshots: JsonObject[] }>)["robot-arm-6dof"]!;
const mug = {
  name: "mug",
  position: [0.42, 0.18, 0.12],
  orientation: [Math.SQRT1_2, 0, Math.SQRT1_2, 0],
  shape: "cylinder" as const,
  size: [0.08, 0.08, 0.12],
  color: "green",
};
const live = trial(
  0,
  makeSpec("robot-arm-6dof", { title: "Reach the mug", goals: [mug], workspace: { min: [-0.6, -0.6, 0.03], max: [0.6, 0.6, 0.9] } }),
  { active: true },
);
const welcome = {
  type: "welcome",
  trial_index: 0,
  tick_hz: 60,
  tick: 0,
  resumed: false,
  scene: sample.scene,
  snapshot: sample.snapshots[0],
  control: {
    axes: ["x", "y", "z", "roll", "pitch", "yaw"],
    actions: ["mode:0", "mode:1"],
    keys: { ArrowRight: "+x", "1": "mode:0", "2": "mode:1" },
  },
};

/** What jsdom gives without the canvas package: no WebGL; here a 2-D context that records its calls. */
function stubCanvas() {
  const calls: string[] = [];
  HTMLCanvasElement.prototype.getContext = function (this: HTMLCanvasElement, kind: string) {
    if (kind !== "2d") return null;
    const target: Record<string | symbol, unknown> = { canvas: this };
    return new Proxy(target, {
      get: (t, key) => (key in t ? t[key] : (..._args: unknown[]) => void calls.push(String(key))),
      set: (t, key, value) => {
        t[key] = value;
        return true;
      },
    });
  } as never;
  return calls;
}

async function startTrial() {
  const { api } = fakeApi({ get: async () => state(live) });
  const view = render(<SessionRunner slug="demo" search="" api={api} />);
  await waitFor(() => expect(FakeWebSocket.instances).toHaveLength(1));
  const ws = FakeWebSocket.instances[0] as FakeWebSocket;
  act(() => ws.open());
  act(() => ws.receive(welcome));
  return { ws, view, canvas: screen.getByTestId("live-canvas") };
}

let restore: () => void;
const getContext = HTMLCanvasElement.prototype.getContext;
beforeEach(() => {
  localStorage.clear();
  restore = FakeWebSocket.install();
});
afterEach(() => {
  cleanup();
  restore();
  HTMLCanvasElement.prototype.getContext = getContext;
});

describe("the 6-DoF arm without WebGL", () => {
  it("has no WebGL painter", () => {
    stubCanvas();
    const canvas = document.createElement("canvas");
    const ctx = canvas.getContext("2d") as CanvasRenderingContext2D;
    expect(createWebGLPainter(ctx, arm6Renderer.scene(sample.scene))).toBeNull();
  });

  it("is drawn on the 2-D canvas, and the canvas says so", async () => {
    const calls = stubCanvas();
    const painter = vi.spyOn(arm6Renderer, "painter");
    const { canvas } = await startTrial();
    expect(screen.getByTestId("live-mode").textContent).toMatch(/Translation/);
    expect(painter).toHaveBeenCalledTimes(1);
    await expect(painter.mock.results[0]?.value).resolves.toBeNull();
    await waitFor(() => expect(calls.filter((c) => c === "fillText").length).toBeGreaterThan(2)); // the objects' names, "seen from above"
    expect(canvas.getAttribute("data-renderer")).toBe("canvas2d");
  });
});

describe("the 6-DoF arm's own painter", () => {
  function fakePainter(paints: boolean[]) {
    const painted: number[] = [];
    let disposed = 0;
    const painter: Painter<Arm6Scene, Arm6Snap> = {
      kind: "webgl",
      paint: (frame) => {
        painted.push(frame.alpha);
        return paints[painted.length - 1] ?? true;
      },
      dispose: () => {
        disposed += 1;
      },
    };
    return { painter, painted, disposed: () => disposed };
  }

  it("takes over once loaded and is disposed with the trial", async () => {
    const calls = stubCanvas();
    const fake = fakePainter([]);
    vi.spyOn(arm6Renderer, "painter").mockResolvedValue(fake.painter);
    const { canvas, view } = await startTrial();
    await waitFor(() => expect(canvas.getAttribute("data-renderer")).toBe("webgl"));
    await waitFor(() => expect(fake.painted.length).toBeGreaterThan(1));
    const drawnIn2d = calls.length;
    await waitFor(() => expect(fake.painted.length).toBeGreaterThan(3));
    expect(calls.length).toBe(drawnIn2d); // the host's 2-D drawing has stopped
    view.unmount();
    expect(fake.disposed()).toBe(1);
  });

  it("hands back to the 2-D drawing when it cannot paint any more", async () => {
    const calls = stubCanvas();
    const fake = fakePainter([true, false]);
    vi.spyOn(arm6Renderer, "painter").mockResolvedValue(fake.painter);
    const { canvas } = await startTrial();
    await waitFor(() => expect(fake.painted.length).toBe(2));
    await waitFor(() => expect(canvas.getAttribute("data-renderer")).toBe("canvas2d"));
    expect(fake.disposed()).toBe(1);
    const before = calls.filter((c) => c === "fillText").length;
    await waitFor(() => expect(calls.filter((c) => c === "fillText").length).toBeGreaterThan(before));
    expect(fake.painted).toHaveLength(2);
  });
});
