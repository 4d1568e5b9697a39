// Live trials in Debian's chromium: a participant drives a grid world, the point robot, a
// differential drive and the planar arm with scripted keys, reloading in the middle of the
// point-robot trial (which resumes where it was); the export then holds what happened.
// Also: another window taking a trial over, and a server restart in the middle of a trial.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, exportFiles, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";
import {
  live,
  running,
  painted,
  until,
  hold,
  settled,
  stored,
  gridTrial,
  pointRobotTrial,
  driveTrial,
  armTrial,
  stepsOf,
  assertContiguous,
} from "./drivers.mjs";

const LIVE = `${REPO}/tests/e2e/fixtures/live.json`;
const SLUG = "live-e2e";
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

test("a participant completes four live trials with scripted keys and a reload that resumes", async () => {
  const server = await startServer([LIVE], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1100, height: 700 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-live`);
    await gridTrial(page);
    await pointRobotTrial(page);
    await driveTrial(page);
    await armTrial(page);
    await page.getByTestId("completion").waitFor();
    assert.match(await page.getByTestId("completion-code").innerText(), /LIVE-E2E/);
    const latency = await page.evaluate(() => window.__remotehriLatency ?? []);
    assert.ok(latency.length > 20, `latency samples: ${latency.length}`);
    assert.deepEqual(errors, []);

    const files = await exportFiles(server.url, SLUG, "json");
    const trials = JSON.parse(files["trials.json"]);
    const steps = JSON.parse(files["steps.json"]);
    assert.deepEqual(
      trials.map((t) => t.trial_type),
      ["grid-world", "point-robot-modes", "continuous-world", "robot-arm"],
    );
    for (const t of trials) assert.equal(t.response.success, true, `trial ${t.trial_index} succeeded`);
    for (const index of [0, 1, 2, 3]) assertContiguous(steps, index);

    const inputs = (index) => stepsOf(steps, index).map((s) => s.input);
    const anyHeld = (index, key) => inputs(index).some((i) => i.keys.includes(key));
    // Grid moves are presses; the other worlds are driven by held keys.
    assert.equal(
      inputs(0)
        .flatMap((i) => i.pressed)
        .filter((k) => k === "ArrowRight").length,
      3,
    );
    assert.ok(anyHeld(1, "ArrowRight") && anyHeld(1, "ArrowUp"), "the point robot's steps hold ArrowRight, then ArrowUp");
    assert.ok(anyHeld(2, "ArrowUp"), "the drive's steps hold ArrowUp");
    assert.ok(anyHeld(3, "ArrowRight"), "the arm's steps hold ArrowRight");
    // The held keys moved the robots: commands along the axes the keys are bound to.
    assert.ok(
      stepsOf(steps, 1).some((s) => s.command.velocity[0] === 1),
      "ArrowRight commanded +x",
    );
    assert.ok(
      stepsOf(steps, 2).some((s) => s.command.velocity[0] === 1),
      "ArrowUp commanded +linear",
    );
    // The point robot switched mode once (Space), after the reload.
    const switches = stepsOf(steps, 1)
      .flatMap((s) => s.events)
      .filter((e) => e.kind === "mode_switch");
    assert.deepEqual(
      switches.map((e) => [e.from, e.to]),
      [[0, 1]],
    );
    const last = stepsOf(steps, 1).at(-1);
    assert.ok(last.events.some((e) => e.kind === "goal"));
    assert.equal(last.snapshot.success, true);
  } finally {
    await page.close();
    await server.stop();
  }
});

test("a second window takes a live trial over; the first says so and can take it back", async () => {
  const server = await startServer([LIVE], sqliteUrl());
  const context = await browser.newContext();
  try {
    const first = await context.newPage();
    await first.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-two-windows`);
    await running(first, 0);
    const second = await context.newPage(); // same browser storage: the same session
    await second.goto(`${server.url}/e/${SLUG}`);
    await running(second, 0);
    const banner = first.getByTestId("live-replaced");
    await banner.waitFor();
    assert.match(await banner.innerText(), /another window/);
    await first.getByTestId("live-take-over").click();
    await running(first, 0);
    await second.getByTestId("live-replaced").waitFor();
    // The window that holds the trial plays on.
    await first.bringToFront();
    await first.keyboard.press("ArrowRight");
    await until(first, (s) => s.human.x === 1);
  } finally {
    await context.close();
    await server.stop();
  }
});

test("a server restart in the middle of a trial shows a reconnecting banner, then the trial resumes", async () => {
  const database = sqliteUrl();
  let server = await startServer([LIVE], database);
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-restart`);
    await running(page, 0);
    await page.keyboard.press("ArrowRight");
    await until(page, (s) => s.human.x === 1);
    await stored(page, 0, (await live(page)).tick); // the server has logged the step (it flushes every half second)
    await server.stop();
    const banner = page.getByTestId("live-reconnecting");
    await banner.waitFor();
    assert.match(await banner.innerText(), /reconnecting/i);
    server = await startServer([LIVE], database, server.port);
    await running(page, 0);
    await banner.waitFor({ state: "detached" });
    const state = await live(page);
    assert.equal(state.resumed, true);
    assert.deepEqual(state.snapshot.human, { x: 1, y: 0 });
    await page.keyboard.press("ArrowRight");
    await until(page, (s) => s.human.x === 2);
  } finally {
    await page.close();
    await server.stop();
  }
});

test("the 6-DoF arm is drawn in 3-D and its hand follows the keys of each mode", async () => {
  const server = await startServer([`${REPO}/tests/e2e/fixtures/live-arm6.json`], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  // Each painter the canvas reports (data-renderer), with the share of the canvas it had drawn two frames later.
  await page.addInitScript(() => {
    window.__arm6Painters = [];
    const ink = (canvas) => {
      const { data } = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height);
      let n = 0;
      for (let i = 0; i < data.length; i += 4) if (data[i] < 240 || data[i + 1] < 240 || data[i + 2] < 240) n += 1;
      return n / (data.length / 4);
    };
    new MutationObserver(() => {
      const canvas = document.querySelector('[data-testid="live-canvas"]');
      const kind = canvas?.getAttribute("data-renderer");
      if (!kind || window.__arm6Painters.at(-1)?.kind === kind) return;
      const entry = { kind, ink: null };
      window.__arm6Painters.push(entry);
      requestAnimationFrame(() =>
        requestAnimationFrame(() => {
          entry.ink = ink(canvas);
        }),
      );
    }).observe(document, { subtree: true, childList: true, attributes: true, attributeFilter: ["data-renderer"] });
  });
  try {
    await page.goto(`${server.url}/e/live-arm6?PROLIFIC_PID=e2e-arm6`);
    await running(page, 0);
    // Drawn in 2-D until three.js has loaded, then with WebGL (chromium --disable-gpu: SwiftShader).
    await page.waitForFunction(() => window.__arm6Painters.some((p) => p.kind === "webgl" && p.ink !== null), null, { timeout: 15_000 });
    const painters = await page.evaluate(() => window.__arm6Painters);
    assert.equal(painters[0].kind, "canvas2d");
    const webgl = painters.find((p) => p.kind === "webgl");
    assert.ok(webgl.ink > 0.02, `WebGL drew the world (${(webgl.ink * 100).toFixed(1)} % of the canvas)`);
    const mode = page.getByTestId("live-mode");
    assert.match(await mode.innerText(), /Translation/);
    const start = (await live(page)).snapshot.hand;
    await hold(page, "ArrowRight", (s, x0) => s.hand.position[0] > x0 + 0.03, start.position[0]);
    const moved = await settled(page, (s) => s.snapshot.hand); // where the hand stopped after the key-up
    assert.ok(
      Math.abs(moved.position[1] - start.position[1]) < 0.01 && Math.abs(moved.position[2] - start.position[2]) < 0.01,
      "ArrowRight moved the hand along x only",
    );
    await page.keyboard.press("1"); // mode:1, direct switching
    await mode.filter({ hasText: "Rotation" }).waitFor();
    assert.match(await page.getByTestId("live-keys").innerText(), /counter-clockwise \(seen from above\)/);
    await hold(page, "q", (s, w) => Math.abs(s.hand.orientation[0] - w) > 0.02, moved.orientation[0]);
    const turned = (await live(page)).snapshot.hand;
    assert.ok(Math.hypot(...turned.position.map((v, i) => v - moved.position[i])) < 0.01, "turning keeps the fingertips in place");
    // Software WebGL too slow for the frame rate hands back to the 2-D drawing once, early on.
    const last = await page.getByTestId("live-canvas").getAttribute("data-renderer");
    assert.ok(last === "webgl" || last === "canvas2d", `painted with ${last}`);
    assert.ok((await painted(page)) > 0.02, "the world is drawn at the end");
  } finally {
    await page.close();
    await server.stop();
  }
});
