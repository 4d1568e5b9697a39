// Live trials in Debian's chromium: a participant drives a grid world, the point robot, a
// differential drive and the planar arm with scripted keys, reloading in the middle of the
// point-robot trial (which resumes where it was); the export then holds what happened.
// Also: another window taking a trial over, and a server restart in the middle of a trial.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, exportFiles, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const LIVE = `${REPO}/tests/e2e/fixtures/live.json`;
const SLUG = "live-e2e";
let browser;

before(async () => { browser = await launchBrowser(); });
after(async () => { await browser?.close(); });

const live = (page) => page.evaluate(() => window.__remotehriLive ?? null);

/** Waits until trial `index` runs live (welcome received, canvas shown). */
async function running(page, index) {
  await page.waitForFunction((i) => {
    const trial = document.querySelector('[data-testid="trial"]');
    const host = document.querySelector('[data-testid="live-trial"]');
    return trial?.getAttribute("data-trial-index") === String(i) && host?.getAttribute("data-live-status") === "running"
      && window.__remotehriLive?.trialIndex === i && window.__remotehriLive?.snapshot !== null;
  }, index, { timeout: 15_000 });
  await page.getByTestId("live-canvas").waitFor();
  await page.waitForFunction(() => document.querySelector('[data-testid="live-canvas"]')?.width > 0);
  await page.waitForTimeout(50); // a few animation frames
  const ink = await painted(page);
  assert.ok(ink > 0.02, `the world is drawn (${(ink * 100).toFixed(1)} % of the canvas)`);
}

/** The share of the canvas's pixels that are not background white (the world was drawn). */
function painted(page) {
  return page.evaluate(() => {
    const canvas = document.querySelector('[data-testid="live-canvas"]');
    const { data } = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height);
    let ink = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i] < 240 || data[i + 1] < 240 || data[i + 2] < 240) ink += 1;
    return ink / (data.length / 4);
  });
}

/** Waits for a condition on the newest snapshot (a function of `snapshot`, evaluated in the page). */
function until(page, predicate, arg, timeout = 10_000) {
  return page.waitForFunction(([source, a]) => {
    const s = window.__remotehriLive?.snapshot;
    // eslint-disable-next-line no-new-func
    return s ? new Function("s", "a", `return (${source})(s, a)`)(s, a) : false;
  }, [predicate.toString(), arg], { timeout, polling: 10 });
}

/** The trial ended with success: the outcome, the post text, then the continuation after its short delay. */
async function finish(page, postText) {
  const done = page.getByTestId("live-done");
  await done.waitFor({ timeout: 15_000 });
  assert.equal(await done.getAttribute("data-success"), "true");
  assert.match(await done.innerText(), /Goal reached!/);
  assert.match(await done.innerText(), postText);
  await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
  await page.keyboard.press("x"); // continueWith: anyKey
}

async function hold(page, key, predicate, arg, timeout) {
  await page.keyboard.down(key);
  try {
    await until(page, predicate, arg, timeout);
  } finally {
    await page.keyboard.up(key);
  }
}

/** Until the robot stands still: two snapshots 150 ms apart with the same pose. */
async function settled(page, read) {
  for (let i = 0; i < 50; i += 1) {
    const a = read(await live(page));
    await page.waitForTimeout(150);
    const b = read(await live(page));
    if (JSON.stringify(a) === JSON.stringify(b)) return b;
  }
  throw new Error("the robot does not come to rest");
}

async function gridTrial(page) {
  await running(page, 0);
  const before = await page.evaluate(() => window.scrollY);
  await page.keyboard.press("PageDown"); // no meaning in this world, and it must not scroll the page
  await page.keyboard.press(" ");
  assert.equal(await page.evaluate(() => window.scrollY), before, "keys do not scroll the page during a live trial");
  for (const x of [1, 2]) {
    await page.keyboard.press("ArrowRight");
    await until(page, (s, a) => s.human.x === a, x);
  }
  await page.keyboard.press("ArrowRight");
  await finish(page, /grid finished/);
}

async function pointRobotTrial(page) {
  await running(page, 1);
  const mode = page.getByTestId("live-mode");
  assert.match(await mode.innerText(), /Horizontal/);
  await hold(page, "ArrowRight", (s) => s.pose.x > 0.49);
  const pose = await settled(page, (l) => l.snapshot.pose);
  assert.ok(Math.abs(pose.x - 0.5) < 0.02, `stopped near x = 0.5, at ${pose.x}`);
  await page.waitForTimeout(800); // the server flushes logged steps every half second

  await page.reload();
  await running(page, 1);
  const resumed = await live(page);
  assert.equal(resumed.resumed, true, "the server resumed the trial");
  assert.equal(await page.getByTestId("live-trial").getAttribute("data-resumed"), "true");
  for (const axis of ["x", "y", "theta"]) {
    assert.ok(Math.abs(resumed.snapshot.pose[axis] - pose[axis]) < 1e-3, `${axis} after the reload: ${resumed.snapshot.pose[axis]} (before: ${pose[axis]})`);
  }
  assert.equal(resumed.snapshot.mode, 0);

  await page.keyboard.press(" "); // mode_next: Vertical
  await until(page, (s) => s.mode === 1);
  await mode.filter({ hasText: "Vertical" }).waitFor();
  assert.equal(await mode.getAttribute("data-mode-index"), "1");
  await page.keyboard.down("ArrowUp");
  try {
    await finish(page, /point robot finished/);
  } finally {
    await page.keyboard.up("ArrowUp");
  }
}

async function driveTrial(page) {
  await running(page, 2);
  await page.keyboard.down("ArrowUp");
  try {
    await page.getByTestId("live-done").waitFor({ timeout: 15_000 });
  } finally {
    await page.keyboard.up("ArrowUp");
  }
  await finish(page, /drive finished/);
}

/** The planar arm in hand mode: hold the arrows towards the goal until the hand is on it (a participant's closed loop). */
async function armTrial(page) {
  await running(page, 3);
  const { scene } = await live(page);
  assert.match(await page.getByTestId("live-mode").innerText(), /Rotate joints/);
  await page.keyboard.press(" ");
  await until(page, (s) => s.mode === 1);
  assert.match(await page.getByTestId("live-mode").innerText(), /Move hand/);
  const held = new Set();
  const set = async (key, on) => {
    if (on && !held.has(key)) { held.add(key); await page.keyboard.down(key); }
    if (!on && held.has(key)) { held.delete(key); await page.keyboard.up(key); }
  };
  const deadline = Date.now() + 20_000;
  try {
    for (;;) {
      const state = await live(page);
      if (state.done) break;
      assert.ok(Date.now() < deadline, `the hand did not reach the goal: ${JSON.stringify(state.snapshot.hand)}`);
      const ex = scene.goal.x - state.snapshot.hand.x;
      const ey = scene.goal.y - state.snapshot.hand.y;
      const band = 0.002;
      await set("ArrowRight", ex > band);
      await set("ArrowLeft", ex < -band);
      await set("ArrowUp", ey > band);
      await set("ArrowDown", ey < -band);
      await page.waitForTimeout(15);
    }
  } finally {
    for (const key of [...held]) await set(key, false);
  }
  await finish(page, /arm finished/);
}

function stepsOf(steps, index) {
  return steps.filter((s) => s.trial_index === index);
}

function assertContiguous(steps, index) {
  const ticks = stepsOf(steps, index).map((s) => s.tick);
  assert.ok(ticks.length > 0, `trial ${index} logged ticks`);
  assert.equal(ticks[0], 1, `trial ${index} starts at tick 1`);
  ticks.forEach((tick, i) => assert.equal(tick, i + 1, `trial ${index}: tick ${i + 1} is logged once, in order`));
}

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
    assert.deepEqual(trials.map((t) => t.trial_type), ["grid-world", "point-robot-modes", "continuous-world", "robot-arm"]);
    for (const t of trials) assert.equal(t.response.success, true, `trial ${t.trial_index} succeeded`);
    for (const index of [0, 1, 2, 3]) assertContiguous(steps, index);

    const inputs = (index) => stepsOf(steps, index).map((s) => s.input);
    const anyHeld = (index, key) => inputs(index).some((i) => i.keys.includes(key));
    // Grid moves are presses; the other worlds are driven by held keys.
    assert.equal(inputs(0).flatMap((i) => i.pressed).filter((k) => k === "ArrowRight").length, 3);
    assert.ok(anyHeld(1, "ArrowRight") && anyHeld(1, "ArrowUp"), "the point robot's steps hold ArrowRight, then ArrowUp");
    assert.ok(anyHeld(2, "ArrowUp"), "the drive's steps hold ArrowUp");
    assert.ok(anyHeld(3, "ArrowRight"), "the arm's steps hold ArrowRight");
    // The held keys moved the robots: commands along the axes the keys are bound to.
    assert.ok(stepsOf(steps, 1).some((s) => s.command.velocity[0] === 1), "ArrowRight commanded +x");
    assert.ok(stepsOf(steps, 2).some((s) => s.command.velocity[0] === 1), "ArrowUp commanded +linear");
    // The point robot switched mode once (Space), after the reload.
    const switches = stepsOf(steps, 1).flatMap((s) => s.events).filter((e) => e.kind === "mode_switch");
    assert.deepEqual(switches.map((e) => [e.from, e.to]), [[0, 1]]);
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
    await page.waitForTimeout(800); // the steps are flushed (every half second)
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
  try {
    await page.goto(`${server.url}/e/live-arm6?PROLIFIC_PID=e2e-arm6`);
    await running(page, 0);
    const mode = page.getByTestId("live-mode");
    assert.match(await mode.innerText(), /Translation/);
    const start = (await live(page)).snapshot.hand;
    await hold(page, "ArrowRight", (s, x0) => s.hand.position[0] > x0 + 0.03, start.position[0]);
    const moved = (await live(page)).snapshot.hand;
    assert.ok(Math.abs(moved.position[1] - start.position[1]) < 0.01 && Math.abs(moved.position[2] - start.position[2]) < 0.01, "ArrowRight moved the hand along x only");
    await page.keyboard.press("1"); // mode:1, direct switching
    await mode.filter({ hasText: "Rotation" }).waitFor();
    assert.match(await page.getByTestId("live-keys").innerText(), /counter-clockwise \(seen from above\)/);
    await hold(page, "q", (s, w) => Math.abs(s.hand.orientation[0] - w) > 0.02, moved.orientation[0]);
    const turned = (await live(page)).snapshot.hand;
    assert.ok(Math.hypot(...turned.position.map((v, i) => v - moved.position[i])) < 0.01, "turning keeps the fingertips in place");
  } finally {
    await page.close();
    await server.stop();
  }
});
