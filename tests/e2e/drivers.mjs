// Scripted participants for live trials in the browser, shared by the live and demo tests.
//
// No sleeps: a driver waits for what it needs (a snapshot, a tick, the export), each with a
// deadline, so a loaded machine makes the tests slower, never wrong. Control loops are paced
// by the server's snapshots: after acting on the snapshot of tick n, a driver waits until the
// server has applied what the page sent (a snapshot's `ack` reaches the page's `sent`) and
// stepped past n.
import assert from "node:assert/strict";
import { exportUntil } from "./harness.mjs";

export const live = (page) => page.evaluate(() => window.__remotehriLive ?? null);

/**
 * Waits until the server has stepped past tick `tick` with every input the page sent applied
 * (or the trial is done); returns the newest tick.
 */
export async function stepped(page, tick, timeout = 10_000) {
  const handle = await page.waitForFunction(
    (t) => {
      const l = window.__remotehriLive;
      return l && (l.done || (l.tick > t && l.ack >= l.sent)) ? { tick: l.tick } : null;
    },
    tick,
    { timeout },
  );
  return (await handle.jsonValue()).tick;
}

/** Waits until the server has stepped `ticks` ticks past tick `tick` (or the trial is done). */
export function ticksAfter(page, tick, ticks, timeout = 10_000) {
  return page.waitForFunction(
    ([t, k]) => {
      const l = window.__remotehriLive;
      return l && (l.done || l.tick >= t + k);
    },
    [tick, ticks],
    { timeout },
  );
}

/** The server and experiment of the page (`<server>/e/<slug>...`), for the export. */
function experimentOf(page) {
  const { origin, pathname } = new URL(page.url());
  return { url: origin, slug: pathname.split("/")[2] };
}

/** Waits until the server has stored the logged steps of trial `index` up to tick `tick` (it flushes them in batches). */
export async function stored(page, index, tick, timeout = 10_000) {
  const { url, slug } = experimentOf(page);
  await exportUntil(
    url,
    slug,
    "json",
    (files) => JSON.parse(files["steps.json"]).some((s) => s.trial_index === index && s.tick >= tick),
    timeout,
  );
}

/** The share of the canvas's pixels that are not background white (the world was drawn), as an expression in the page. */
const INK = `(() => {
  const canvas = document.querySelector('[data-testid="live-canvas"]');
  const { data } = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height);
  let ink = 0;
  for (let i = 0; i < data.length; i += 4) if (data[i] < 240 || data[i + 1] < 240 || data[i + 2] < 240) ink += 1;
  return ink / (data.length / 4);
})()`;

/** Waits until trial `index` runs live (welcome received, canvas shown). */
export async function running(page, index) {
  await page.waitForFunction(
    (i) => {
      const trial = document.querySelector('[data-testid="trial"]');
      const host = document.querySelector('[data-testid="live-trial"]');
      return (
        trial?.getAttribute("data-trial-index") === String(i) &&
        host?.getAttribute("data-live-status") === "running" &&
        window.__remotehriLive?.trialIndex === i &&
        window.__remotehriLive?.snapshot !== null
      );
    },
    index,
    { timeout: 15_000 },
  );
  await page.getByTestId("live-canvas").waitFor();
  await page.waitForFunction(() => document.querySelector('[data-testid="live-canvas"]')?.width > 0);
  // The draw loop paints on the next animation frames; the assertion below says how much if it never does.
  await page.waitForFunction(`${INK} > 0.02`, null, { timeout: 5_000 }).catch((error) => {
    if (error.name !== "TimeoutError") throw error;
  });
  const ink = await painted(page);
  assert.ok(ink > 0.02, `the world is drawn (${(ink * 100).toFixed(1)} % of the canvas)`);
}

/** The share of the canvas's pixels that are not background white (the world was drawn). */
export function painted(page) {
  return page.evaluate(INK);
}

/** Waits for a condition on the newest snapshot (a function of `snapshot`, evaluated in the page). */
export async function until(page, predicate, arg, timeout = 10_000) {
  // Playwright defines the predicate in the page: the page's Content-Security-Policy (no
  // 'unsafe-eval') refuses an eval or `new Function` of the page's own scripts.
  untilCount += 1;
  const name = `__until${untilCount}`;
  await page.evaluate(`window.${name} = (${predicate.toString()});`);
  return page.waitForFunction(
    ([n, a]) => {
      const s = window.__remotehriLive?.snapshot;
      return s ? window[n](s, a) : false;
    },
    [name, arg],
    { timeout, polling: 10 },
  );
}
let untilCount = 0;

/** The trial ended with success: the outcome, the post text, then the continuation after its short delay. */
export async function finish(page, postText) {
  const done = page.getByTestId("live-done");
  await done.waitFor({ timeout: 15_000 });
  assert.equal(await done.getAttribute("data-success"), "true");
  assert.match(await done.innerText(), /Goal reached!/);
  assert.match(await done.innerText(), postText);
  await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
  await page.keyboard.press("x"); // continueWith: anyKey
}

export async function hold(page, key, predicate, arg, timeout) {
  await page.keyboard.down(key);
  try {
    await until(page, predicate, arg, timeout);
  } finally {
    await page.keyboard.up(key);
  }
}

/**
 * Until the robot stands still: two snapshots `ticks` ticks apart (150 ms at 60 Hz) with the
 * same pose, everything the page sent applied. Returns what `read` reads and the tick of it.
 */
export async function settledAt(page, read, ticks = 9) {
  for (let i = 0; i < 50; i += 1) {
    const first = await live(page);
    const applied = await stepped(page, first.tick - 1); // the page's last input (a key-up) is applied
    await ticksAfter(page, applied, ticks);
    const second = await live(page);
    if (JSON.stringify(read(first)) === JSON.stringify(read(second))) return { value: read(second), tick: second.tick };
  }
  throw new Error("the robot does not come to rest");
}

/** Until the robot stands still (`settledAt`): what `read` reads then. */
export async function settled(page, read, ticks) {
  return (await settledAt(page, read, ticks)).value;
}

export async function gridTrial(page, index = 0, post = /grid finished/) {
  await running(page, index);
  const before = await page.evaluate(() => window.scrollY);
  await page.keyboard.press("PageDown"); // no meaning in this world, and it must not scroll the page
  await page.keyboard.press(" ");
  assert.equal(await page.evaluate(() => window.scrollY), before, "keys do not scroll the page during a live trial");
  for (const x of [1, 2]) {
    await page.keyboard.press("ArrowRight");
    await until(page, (s, a) => s.human.x === a, x);
  }
  await page.keyboard.press("ArrowRight");
  await finish(page, post);
}

export async function pointRobotTrial(page, index = 1, post = /point robot finished/) {
  await running(page, index);
  const mode = page.getByTestId("live-mode");
  assert.match(await mode.innerText(), /Horizontal/);
  await hold(page, "ArrowRight", (s) => s.pose.x > 0.49);
  const { value: pose, tick } = await settledAt(page, (l) => l.snapshot.pose);
  assert.ok(Math.abs(pose.x - 0.5) < 0.02, `stopped near x = 0.5, at ${pose.x}`);
  await stored(page, index, tick); // the server has logged where it stopped

  await page.reload();
  await running(page, index);
  const resumed = await live(page);
  assert.equal(resumed.resumed, true, "the server resumed the trial");
  assert.equal(await page.getByTestId("live-trial").getAttribute("data-resumed"), "true");
  for (const axis of ["x", "y", "theta"]) {
    assert.ok(
      Math.abs(resumed.snapshot.pose[axis] - pose[axis]) < 1e-3,
      `${axis} after the reload: ${resumed.snapshot.pose[axis]} (before: ${pose[axis]})`,
    );
  }
  assert.equal(resumed.snapshot.mode, 0);

  await page.keyboard.press(" "); // mode_next: Vertical
  await until(page, (s) => s.mode === 1);
  await mode.filter({ hasText: "Vertical" }).waitFor();
  assert.equal(await mode.getAttribute("data-mode-index"), "1");
  await page.keyboard.down("ArrowUp");
  try {
    await finish(page, post);
  } finally {
    await page.keyboard.up("ArrowUp");
  }
}

export async function driveTrial(page, index = 2, post = /drive finished/) {
  await running(page, index);
  await page.keyboard.down("ArrowUp");
  try {
    await page.getByTestId("live-done").waitFor({ timeout: 15_000 });
  } finally {
    await page.keyboard.up("ArrowUp");
  }
  await finish(page, post);
}

/** The planar arm in hand mode: hold the arrows towards the goal until the hand is on it (a participant's closed loop). */
export async function armTrial(page, index = 3, post = /arm finished/) {
  await running(page, index);
  const { scene } = await live(page);
  assert.match(await page.getByTestId("live-mode").innerText(), /Rotate joints/);
  await page.keyboard.press(" ");
  await until(page, (s) => s.mode === 1);
  // The snapshot's mode reaches the page's state before React has drawn its label: wait for it.
  await page
    .getByTestId("live-mode")
    .filter({ hasText: /Move hand/ })
    .waitFor({ timeout: 10_000 });
  const held = new Set();
  const set = async (key, on) => {
    if (on && !held.has(key)) {
      held.add(key);
      await page.keyboard.down(key);
    }
    if (!on && held.has(key)) {
      held.delete(key);
      await page.keyboard.up(key);
    }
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
      await stepped(page, state.tick);
    }
  } finally {
    for (const key of [...held]) await set(key, false);
  }
  await finish(page, post);
}

/** The 6-DoF arm in its translation mode: hold the keys of each axis towards the target goal until the fingertips are on it. */
export async function arm6Trial(page, index, post = /6-DoF arm finished/) {
  await running(page, index);
  const { scene } = await live(page);
  assert.match(await page.getByTestId("live-mode").innerText(), /Translation/);
  const target = scene.goals[scene.target_goal ?? 0].position;
  const keys = [
    ["ArrowRight", "ArrowLeft"],
    ["ArrowUp", "ArrowDown"],
    ["r", "f"],
  ]; // +/- x, y, z
  const held = new Set();
  const set = async (key, on) => {
    if (on && !held.has(key)) {
      held.add(key);
      await page.keyboard.down(key);
    }
    if (!on && held.has(key)) {
      held.delete(key);
      await page.keyboard.up(key);
    }
  };
  const deadline = Date.now() + 20_000;
  try {
    for (;;) {
      const state = await live(page);
      if (state.done) break;
      assert.ok(Date.now() < deadline, `the fingertips did not reach the goal: ${JSON.stringify(state.snapshot.hand)}`);
      for (const [axis, [plus, minus]] of keys.entries()) {
        const error = target[axis] - state.snapshot.hand.position[axis];
        await set(plus, error > 0.004);
        await set(minus, error < -0.004);
      }
      await stepped(page, state.tick);
    }
  } finally {
    for (const key of [...held]) await set(key, false);
  }
  await finish(page, post);
}

export function stepsOf(steps, index) {
  return steps.filter((s) => s.trial_index === index);
}

export function assertContiguous(steps, index) {
  const ticks = stepsOf(steps, index).map((s) => s.tick);
  assert.ok(ticks.length > 0, `trial ${index} logged ticks`);
  assert.equal(ticks[0], 1, `trial ${index} starts at tick 1`);
  ticks.forEach((tick, i) => assert.equal(tick, i + 1, `trial ${index}: tick ${i + 1} is logged once, in order`));
}

/** The point robot through a sip-and-puff's keyboard stand-ins: a held soft puff (↑) to the mug at +x; the panel names the device and its actions. */
export async function sipAndPuffTrial(page, index, post = /sip-and-puff robot finished/) {
  await running(page, index);
  const device = page.getByTestId("live-device");
  assert.equal(await device.getAttribute("data-phase"), "waiting");
  assert.match(await device.innerText(), /Soft puff\s+move \+ along the active mode/);
  assert.equal(await page.getByTestId("device-signal").getAttribute("data-state"), "waiting");
  assert.match(await page.getByTestId("live-keys").innerText(), /stand-ins for your device/);
  await page.keyboard.down("ArrowUp");
  try {
    await finish(page, post);
  } finally {
    await page.keyboard.up("ArrowUp");
  }
}
