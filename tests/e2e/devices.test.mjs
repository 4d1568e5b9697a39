// Assistive devices in Debian's chromium, through a scripted gamepad (a shim replacing
// `navigator.getGamepads`): a device check that adjusts a sip-and-puff's thresholds, the
// input-distortion test answered with the pad by a participant who swaps soft puff and sip,
// a corrective-assistance trial whose fitted p(phi_m | phi_i) turns those sips into puffs, a
// point robot driven by the pressure signal with a mode switch (one hard puff), and a 6-DoF
// arm driven by a 2-axis joystick and a mode button. The export holds the fitted matrix, the
// corrections, the raw samples, the classified actions and the modes.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, exportFiles, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";
import { live, running, stepped, ticksAfter } from "./drivers.mjs";

const FIXTURE = `${REPO}/tests/e2e/fixtures/devices.json`;
const SLUG = "devices-e2e";
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

/**
 * In the page, before any script: one scripted pad that `window.__pad` describes. Like a
 * browser's, its `timestamp` is the time of its last change: a virtual clock (ms, started at
 * the page's performance.now()) that each `__setPad` advances by its `dt` (default 1), so a
 * hold lasts as long as the test says, however long the page took to see it. `reads` counts
 * the page's getGamepads() calls since the last change.
 */
function gamepadShim() {
  const pad = {
    connected: false,
    id: "Scripted pad (Vendor: 1234 Product: 5678)",
    axes: [0, 0, 0, 0],
    buttons: new Array(17).fill(false),
    timestamp: 1 + performance.now(),
    reads: 0,
  };
  window.__pad = pad;
  const snapshot = () => ({
    id: pad.id,
    index: 0,
    connected: true,
    mapping: "standard",
    timestamp: pad.timestamp,
    axes: [...pad.axes],
    buttons: pad.buttons.map((pressed) => ({ pressed, touched: pressed, value: pressed ? 1 : 0 })),
    vibrationActuator: null,
  });
  Object.defineProperty(Navigator.prototype, "getGamepads", {
    configurable: true,
    value: () => {
      pad.reads += 1;
      return pad.connected ? [snapshot(), null, null, null] : [null, null, null, null];
    },
  });
  window.__setPad = ({ dt = 1, ...patch }) => {
    const wasConnected = pad.connected;
    Object.assign(pad, patch);
    pad.timestamp += dt;
    pad.reads = 0;
    if (pad.connected && !wasConnected) window.dispatchEvent(new Event("gamepadconnected"));
  };
}

/** Changes the pad (`dt`: ms on the pad's clock since its last change) without waiting for the page. */
const setPad = (page, patch) => page.evaluate((p) => window.__setPad(p), patch);

/**
 * Changes the pad and waits until the page has read it: two getGamepads() calls since the
 * change, so every poll that read it has handled it (a poll reads and handles in one task).
 * A live trial that has just ended (at its goal) polls no more: then there is nothing to wait for.
 */
async function padRead(page, patch) {
  await setPad(page, patch);
  await page.waitForFunction(() => window.__pad.reads >= 2 || window.__remotehriLive?.done === true, null, { timeout: 10_000 });
}

/** Pressure on gamepad axis 1, as the fixture's sip-and-puff reports it; the page has read it. */
const pressure = (page, p, dt) => padRead(page, { axes: [0, p, 0, 0], ...(dt === undefined ? {} : { dt }) });

/**
 * In a live trial: changes the pad, waits until the page has read it and a tick has applied
 * what the page sent (a snapshot's `ack` reached the page's `sent`); returns that tick.
 */
async function padApplied(page, patch) {
  await padRead(page, patch);
  const handle = await page.waitForFunction(
    () => {
      const l = window.__remotehriLive;
      return l && (l.done || l.ack >= l.sent) ? { tick: l.tick } : null;
    },
    null,
    { timeout: 10_000 },
  );
  return (await handle.jsonValue()).tick;
}

/** Holds pressure `p` for at least `ticks` ticks of the live trial. */
async function breathe(page, p, ticks = 1) {
  const tick = await padApplied(page, { axes: [0, p, 0, 0] });
  if (ticks > 1) await ticksAfter(page, tick, ticks - 1);
}

async function deviceCheck(page) {
  const signal = page.getByTestId("device-signal");
  await signal.waitFor();
  assert.equal(await signal.getAttribute("data-state"), "waiting");
  assert.match(await page.getByTestId("trial").innerText(), /Press a button on your device/);
  await padRead(page, { connected: true });
  await padRead(page, { buttons: [true, ...new Array(16).fill(false)] }); // the gesture that shows the pad
  await page.waitForFunction(() => document.querySelector('[data-testid="device-signal"]')?.dataset.state === "connected");
  await padRead(page, { buttons: new Array(17).fill(false) });
  await pressure(page, 0.45);
  const classified = () => page.getByTestId("device-signal").getAttribute("data-classified");
  await page.waitForFunction(() => document.querySelector('[data-testid="device-signal"]')?.dataset.classified === "soft_puff");
  // A weak puffer: the hard puff starts at 0.4, the soft band ends at 0.3.
  await page.getByTestId("threshold-puff-softLimit").fill("0.3");
  await page.getByTestId("threshold-puff-hard").fill("0.4");
  await pressure(page, 0);
  await page.waitForFunction(() => document.querySelector('[data-testid="device-signal"]')?.dataset.classified === "none");
  await pressure(page, 0.45);
  await page.waitForFunction(() => document.querySelector('[data-testid="device-signal"]')?.dataset.classified === "hard_puff");
  assert.equal(await classified(), "hard_puff");
  await pressure(page, 0);
  await page.getByTestId("continue").and(page.locator(":enabled")).click();
}

/** What this participant does when prompted: the soft actions swapped, the hard ones right. */
const PRODUCED = { soft_puff: -0.25, soft_sip: 0.2, hard_puff: 0.8, hard_sip: -0.8 };

/**
 * The input-distortion test answered with the pad: each prompt's action (as this participant
 * produces it), then rest. A soft breath counts at its release after 120 ms in the band by the
 * pad's clock: this one lasts 250 ms on it (a hard one 150 ms), whatever the page's frame rate.
 */
async function calibrationByPad(page) {
  await page.getByTestId("calibration-start").click();
  for (let i = 0; i < 4; i += 1) {
    const prompt = page.locator(`[data-testid="calibration-prompt"][data-index="${i}"]`);
    await prompt.waitFor(); // its device window is open: it opens in the commit that shows the prompt
    const p = PRODUCED[await prompt.getAttribute("data-prompt")];
    await pressure(page, p);
    await pressure(page, 0, Math.abs(p) > 0.5 ? 150 : 250);
    await prompt.waitFor({ state: "detached" }); // answered
  }
  await page.getByTestId("calibration-done").waitFor();
  await page.getByTestId("continue").and(page.locator(":enabled")).click();
}

/** The pad drives the robot once it has rested (the trial waits for rest before it sends any of it). */
async function padLive(page) {
  await setPad(page, { axes: [0, 0, 0, 0] });
  await page.waitForFunction(() => document.querySelector('[data-testid="live-device"]')?.dataset.phase === "live");
}

/** Sips all the way to the mug at +x: the calibrated corrective assistance reads them as the puffs they mean. */
async function correctedTrial(page) {
  await running(page, 2);
  await padLive(page);
  await breathe(page, -0.25);
  const done = page.getByTestId("live-done");
  await done.waitFor({ timeout: 20_000 });
  await setPad(page, { axes: [0, 0, 0, 0] });
  assert.equal(await done.getAttribute("data-success"), "true");
  await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
  await page.keyboard.press("x");
}

/**
 * Soft puffs and sips along the active mode's axis; one hard puff (mode_next) when it is
 * reached. Far off, the robot runs on a held soft breath, checked every tick; near, it moves in
 * nudges (a breath, then rest) and is looked at again standing still, so it stops within the
 * band however late the page's breaths reach the server.
 */
async function pressureTrial(page) {
  await running(page, 3);
  const panel = page.getByTestId("device-signal");
  await panel.waitFor();
  await padLive(page);
  const deadline = Date.now() + 30_000;
  const BAND = 0.012; // |x error| at the switch: the goal (0.03 around it) is reached in mode 1 without a second breath
  let breaths = 0;
  let held = 0;
  const hold = async (p) => {
    if (p !== held) await breathe(page, p);
    held = p;
  };
  for (;;) {
    const state = await live(page);
    if (state.done) break;
    assert.ok(Date.now() < deadline, `the robot did not reach the mug: ${JSON.stringify(state.snapshot.pose)}`);
    const { pose, mode } = state.snapshot;
    const error = mode === 0 ? 0.4 - pose.x : mode === 1 ? 0.5 - pose.y : 0;
    if (Math.hypot(0.4 - pose.x, 0.5 - pose.y) < 0.02) {
      // there: the goal ends the trial
      await hold(0);
      await stepped(page, state.tick);
      continue;
    }
    if (Math.abs(error) > BAND) {
      await hold(error > 0 ? 0.2 : -0.25); // soft puff (0.1..0.3) or soft sip (0.1..0.4)
      if (Math.abs(error) < 0.04) await hold(0); // near: a nudge
      await stepped(page, state.tick);
      continue;
    }
    await hold(0);
    // One hard breath (modeNext): up through the soft band, hard for two ticks or more, down and out.
    await padRead(page, { axes: [0, 0.25, 0, 0] });
    await breathe(page, 0.8, 2);
    await breathe(page, 0.25);
    await breathe(page, 0);
    breaths += 1;
    await page.waitForFunction((m) => window.__remotehriLive?.snapshot?.mode !== m || window.__remotehriLive?.done, mode, {
      timeout: 3000,
    });
  }
  await setPad(page, { axes: [0, 0, 0, 0] });
  const done = page.getByTestId("live-done");
  await done.waitFor({ timeout: 5000 });
  assert.equal(await done.getAttribute("data-success"), "true");
  assert.equal(breaths, 1);
  await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
  await page.keyboard.press("x");
}

/** Fig. 5.5's 2-axis joystick modes under direct switching: button k selects mode k. */
const MODE_OF_AXIS = { y: 0, z: 1 }; // mode 0 moves {x, y}, mode 1 {x, z}

/**
 * The stick towards the cup in the active mode; when the mode's axes are there, the button of
 * the mode whose axis is still off (the hand's y can drift a little while it moves in x and z).
 * Paced by the snapshots: each move is applied by the server before the next is chosen.
 */
async function joystickTrial(page) {
  await running(page, 4);
  const goal = [0.4, 0.08, 0.33];
  const deadline = Date.now() + 30_000;
  const stick = (x, y, button = null) =>
    padApplied(page, { axes: [x, y, 0, 0], buttons: Array.from({ length: 17 }, (_, k) => k === button) });
  await padLive(page);
  for (;;) {
    const state = await live(page);
    if (state.done) break;
    assert.ok(Date.now() < deadline, `the hand did not reach the cup: ${JSON.stringify(state.snapshot.hand)}`);
    const hand = state.snapshot.hand.position;
    const errors = { x: goal[0] - hand[0], y: goal[1] - hand[1], z: goal[2] - hand[2] };
    const axes = state.snapshot.mode_axes;
    if (Math.max(...axes.map((a) => Math.abs(errors[a]))) > 0.004) {
      const wanted = axes.map((a) => errors[a] / 0.04);
      const norm = Math.hypot(...wanted);
      const scale = Math.min(1, Math.max(norm, 0.4)) / norm;
      await stick(wanted[0] * scale, -(wanted[1] ?? 0) * scale); // forward is negative on the Gamepad API's y
      await stepped(page, state.tick);
      continue;
    }
    const off = Object.keys(MODE_OF_AXIS).find((a) => !axes.includes(a) && Math.abs(errors[a]) > 0.004);
    const rest = await stick(0, 0);
    await ticksAfter(page, rest, 1); // the hand has stopped
    if (off === undefined) continue; // there: the goal ends the trial
    const mode = state.snapshot.mode;
    await stick(0, 0, MODE_OF_AXIS[off]);
    await stick(0, 0);
    await page.waitForFunction((m) => window.__remotehriLive?.snapshot?.mode !== m || window.__remotehriLive?.done, mode, {
      timeout: 3000,
    });
  }
  await setPad(page, { axes: [0, 0, 0, 0], buttons: new Array(17).fill(false) });
  const done = page.getByTestId("live-done");
  await done.waitFor({ timeout: 5000 });
  assert.equal(await done.getAttribute("data-success"), "true");
}

function csv(text) {
  const rows = [];
  let row = [],
    field = "",
    quoted = false;
  for (let i = 0; i < text.length; i += 1) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') {
        field += '"';
        i += 1;
      } else if (c === '"') quoted = false;
      else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ",") {
      row.push(field);
      field = "";
    } else if (c === "\n") {
      row.push(field.replace(/\r$/, ""));
      rows.push(row);
      row = [];
      field = "";
    } else field += c;
  }
  if (field || row.length) {
    row.push(field);
    rows.push(row);
  }
  const [head, ...body] = rows;
  return body.map((r) => Object.fromEntries(head.map((h, i) => [h, r[i]])));
}

test("a sip-and-puff and a joystick drive live trials through the Gamepad API", async () => {
  const server = await startServer([FIXTURE], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  await page.addInitScript(gamepadShim);
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-devices`);
    await deviceCheck(page);
    await calibrationByPad(page);
    await correctedTrial(page);
    await pressureTrial(page);
    await joystickTrial(page);
    assert.deepEqual(errors, []);

    const files = await exportFiles(server.url, SLUG, "csv");
    const check = csv(files["trials.csv"]).find((r) => r.trial_type === "device-check");
    const response = JSON.parse(check.response);
    assert.equal(response.detected, true);
    assert.equal(response.gamepad.id, "Scripted pad (Vendor: 1234 Product: 5678)");
    assert.equal(response.settings.thresholds.puff.hard, 0.4);

    const json = (text) => (text ? JSON.parse(text) : null);
    const steps = csv(files["steps.csv"]).map((s) => ({
      ...s,
      input: json(s.input),
      events: json(s.events),
      command: json(s.command),
      assistance: json(s.assistance),
    }));
    // The input-distortion test, answered with the pad: the soft actions swapped, each with its raw samples.
    const calibration = JSON.parse(csv(files["trials.csv"]).find((r) => r.trial_type === "interface-calibration").response);
    const answered = Object.fromEntries(calibration.trials.map((t) => [t.prompt, t.response]));
    assert.deepEqual(answered, { soft_puff: "soft_sip", soft_sip: "soft_puff", hard_puff: "hard_puff", hard_sip: "hard_sip" });
    assert.equal(calibration.attempts[0].accuracy, 0.5);
    assert.ok(
      calibration.trials.every((t) => t.samples.some((v) => Math.abs(v - PRODUCED[t.prompt]) < 1e-9)),
      "the raw pressure of each answer is kept",
    );

    // The corrective trial fitted p(phi_m | phi_i) from it (one answer per row, 0.5 pseudo-counts over 5 outcomes) ...
    const corrected = JSON.parse(csv(files["trials.csv"]).find((r) => r.trial_index === "2").response);
    const layer = corrected.assistance.interface;
    assert.deepEqual(layer.fitted, { internal: false, distortion: true });
    const distortion = layer.user.distortion;
    const row = distortion.matrix[distortion.conditions.indexOf("soft_puff")];
    assert.ok(Math.abs(row[distortion.outcomes.indexOf("soft_sip")] - 1.5 / 3.5) < 1e-9, `fitted row: ${row}`);
    // The same, tidy: the prompts the fit used and the fitted cell.
    const prompts = csv(files["prompts.csv"]);
    assert.deepEqual(
      prompts.map((r) => [r.phase, r.fitted]),
      new Array(4).fill(["test", "true"]),
    );
    const cell = csv(files["user_models.csv"]).find(
      (r) => r.trial_index === "2" && r.model === "distortion" && r.condition === "soft_puff" && r.outcome === "soft_sip",
    );
    assert.equal(cell.fitted, "true");
    assert.ok(Math.abs(Number(cell.p) - 1.5 / 3.5) < 1e-9);
    // ... and turned every sip into the puff this participant means: the robot went +x, to the mug.
    const sipped = steps.filter((s) => s.trial_index === "2" && s.input.measured === "soft_sip");
    assert.ok(sipped.length > 30, `${sipped.length} sipping ticks`);
    for (const s of sipped) {
      assert.equal(s.assistance.interface.reason, "corrected");
      assert.equal(s.assistance.interface.phi_out, "soft_puff");
      assert.ok(s.command.velocity[0] > 0);
    }

    const sip = steps.filter((s) => s.trial_index === "3");
    const measured = sip.map((s) => s.input.measured);
    assert.equal(measured.filter((m) => m === "hard_puff").length, 1, "one breath, one hard puff");
    assert.ok(measured.includes("soft_puff"), "soft puffs moved the robot");
    assert.ok(
      sip.some((s) => Array.isArray(s.input.axes) && s.input.axes[1] > 0.15),
      "the raw pressure is logged",
    );
    assert.ok(sip.filter((s) => s.input.classified === "hard_puff").length >= 2, "the breath is classified hard while held");
    // 0.45 would be soft with the default thresholds: the device check's (hard from 0.4) applied.
    const switches = sip.flatMap((s) => s.events.filter((e) => e.kind === "mode_switch"));
    assert.deepEqual(
      switches.map((e) => [e.action, e.from, e.to]),
      [["mode_next", 0, 1]],
    );
    assert.deepEqual([...new Set(sip.map((s) => s.mode))], ["0", "1"]);

    const arm = steps.filter((s) => s.trial_index === "4");
    // Every press of a mode button switched to its mode; the first was button 1 (mode 0 -> 1).
    const presses = arm.filter((s) => s.input.measured.startsWith("button:"));
    const armSwitches = arm.flatMap((s) => s.events.filter((e) => e.kind === "mode_switch"));
    assert.equal(presses[0].input.measured, "button:1");
    assert.deepEqual(
      armSwitches.map((e) => e.action),
      presses.map((s) => `mode:${s.input.measured.slice("button:".length)}`),
    );
    assert.ok(
      arm.some((s) => s.input.deflection?.some((v) => v !== 0)),
      "the stick deflected the hand",
    );
    assert.deepEqual([...new Set(arm.map((s) => s.mode))], ["0", "1"]);
  } finally {
    await page.close();
    await server.stop();
  }
});
