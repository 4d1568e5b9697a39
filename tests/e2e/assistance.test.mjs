// The two passive assistance stimuli in Debian's chromium: an input-distortion calibration of
// the sip-and-puff answered with its emulation keys (one prompt left to run out), an
// assistance-tuning trial answered with a click and a number key, then a live point-robot
// trial whose tuned confidence arbitration starts from those cues. The export holds all three.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, exportFiles, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";
import { finish, running } from "./drivers.mjs";

const FIXTURE = `${REPO}/tests/e2e/fixtures/assistance.json`;
const SLUG = "assistance-e2e";
/** The sip-and-puff's keyboard emulation (stimuli/interfaces/emulation.py). */
const KEY_OF = { soft_puff: "ArrowUp", soft_sip: "ArrowDown", hard_puff: " ", hard_sip: "n" };
const PROMPTS = Object.keys(KEY_OF);
/** The prompt (0-based, in the order shown) that is left to time out. */
const TIMED_OUT = 2;
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

async function trialOfType(page, index, type) {
  await page.waitForFunction(
    ([i, t]) => {
      const trial = document.querySelector('[data-testid="trial"]');
      return trial?.getAttribute("data-trial-index") === String(i) && trial.getAttribute("data-trial-type") === t;
    },
    [index, type],
    { timeout: 15_000 },
  );
}

/** In the page, before any script: every keydown, to read after its dispatch whether its default (scrolling) was prevented. */
function watchKeys() {
  window.__keydowns = [];
  window.addEventListener("keydown", (event) => window.__keydowns.push(event), true);
}

/** Presses `key` and returns window.scrollY once the scroll it started has ended (`scrollend`; keyboard scrolling is animated). */
async function scrollByKey(page, key) {
  await page.evaluate(() => {
    window.__scrolled = null;
    window.addEventListener(
      "scrollend",
      () => {
        window.__scrolled = window.scrollY;
      },
      { once: true },
    );
  });
  await page.keyboard.press(key);
  const handle = await page.waitForFunction(() => window.__scrolled !== null && { y: window.__scrolled }, null, { timeout: 5_000 });
  return (await handle.jsonValue()).y;
}

/** Presses `key`; whether its keydown's default was prevented (so it cannot scroll) and window.scrollY after it. */
async function pressKept(page, key) {
  await page.keyboard.press(key);
  return page.evaluate((k) => ({ prevented: window.__keydowns.findLast((e) => e.key === k)?.defaultPrevented, y: window.scrollY }), key);
}

/** Waits for prompt `index` of the calibration and returns the action it asks for. */
async function prompt(page, index, timeout = 5_000) {
  const handle = await page.waitForFunction(
    (i) => {
      const shown = document.querySelector('[data-testid="calibration-prompt"]');
      return shown?.getAttribute("data-index") === String(i) ? shown.getAttribute("data-prompt") : null;
    },
    index,
    { timeout },
  );
  return handle.jsonValue();
}

async function calibrationTrial(page) {
  await trialOfType(page, 0, "interface-calibration");
  assert.match(await page.getByTestId("instructions").innerText(), /Produce each input with its key/);
  assert.match(await page.getByTestId("calibration-legend").innerText(), /soft puff\s+↑ or W/);
  // A tall page, so that a key that scrolled it would show; in the intro nothing stops one.
  await page.evaluate(() => {
    document.body.style.minHeight = "400vh";
  });
  assert.ok((await scrollByKey(page, "PageDown")) > 0, "PageDown scrolls the tall page in the intro");
  assert.equal(
    await page.evaluate(() => {
      window.scrollTo({ top: 0, behavior: "instant" });
      return window.scrollY;
    }),
    0,
  );
  await page.getByTestId("calibration-start").focus();
  await page.keyboard.press("Enter"); // switch access: the Start button by keyboard
  const shown = [];
  for (let i = 0; i < PROMPTS.length; i += 1) {
    const action = await prompt(page, i, 4_000);
    const seenAt = await page.evaluate(() => performance.now()); // the prompt was in the page by then
    shown.push(action);
    if (i === TIMED_OUT) continue;
    // A participant's reaction time: answer once the prompt has been shown for 150 ms by the page's clock.
    await page.waitForFunction((t) => performance.now() - t >= 150, seenAt);
    const pressed = await pressKept(page, KEY_OF[action]);
    assert.equal(pressed.prevented, true, `${JSON.stringify(KEY_OF[action])} cannot scroll the page (its default is prevented)`);
    assert.equal(pressed.y, 0, `${JSON.stringify(KEY_OF[action])} does not scroll the page`);
  }
  const done = page.getByTestId("calibration-done");
  await done.waitFor({ timeout: 5_000 });
  await page.evaluate(() => {
    document.body.style.minHeight = "";
  });
  await page.getByTestId("continue").and(page.locator(":enabled")).click();
  return shown;
}

async function tuningTrial(page) {
  await trialOfType(page, 1, "assistance-tuning");
  const canListen = await page.evaluate(() => "SpeechRecognition" in window || "webkitSpeechRecognition" in window);
  assert.equal(
    await page.getByTestId("tuning-speech").count(),
    canListen ? 1 : 0,
    "speech is offered exactly where the browser can listen",
  );
  const next = page.getByTestId("continue");
  assert.equal(await next.isDisabled(), true, "minCues 1: no way on without a cue");
  assert.match(await page.getByTestId("tuning-cue-little_more").innerText(), /3\s*A little more/);
  await page.getByTestId("tuning-cue-more").click();
  await page.getByTestId("trial").focus();
  await page.keyboard.press("3"); // A little more
  const list = await page.getByTestId("tuning-cues").locator("li").allInnerTexts();
  assert.deepEqual(list, ["More", "A little more"]);
  await next.and(page.locator(":enabled")).click();
}

async function tunedPointRobotTrial(page) {
  await running(page, 2);
  await page.keyboard.down("ArrowRight");
  try {
    await page.getByTestId("live-done").waitFor({ timeout: 20_000 });
  } finally {
    await page.keyboard.up("ArrowRight");
  }
  await finish(page, /tuned robot finished/);
}

test("a calibration answered by keys, a tuning by a click and a number key, then the tuned live trial", async () => {
  const server = await startServer([FIXTURE], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  await page.addInitScript(watchKeys);
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-assistance`);
    const shown = await calibrationTrial(page);
    await tuningTrial(page);
    await tunedPointRobotTrial(page);
    await page.getByTestId("completion").waitFor();
    assert.match(await page.getByTestId("completion-code").innerText(), /ASSIST-E2E/);
    assert.deepEqual(errors, []);

    const trials = JSON.parse((await exportFiles(server.url, SLUG, "json"))["trials.json"]);
    assert.deepEqual(
      trials.map((t) => t.trial_type),
      ["interface-calibration", "assistance-tuning", "point-robot-modes"],
    );

    const calibration = trials[0].response.trials;
    // One attempt, no practice: the fixture asks for none.
    assert.deepEqual(
      trials[0].response.attempts.map((a) => a.trials),
      [calibration],
    );
    assert.deepEqual(trials[0].response.training, []);
    assert.equal(calibration.length, PROMPTS.length, "one trial per prompt (blocks: 1)");
    assert.deepEqual(
      calibration.map((t) => t.prompt),
      shown,
      "recorded in the order shown",
    );
    assert.deepEqual([...shown].sort(), [...PROMPTS].sort(), "every prompt once");
    calibration.forEach((t, i) => {
      if (i === TIMED_OUT) {
        assert.equal(t.response, null, "the prompt left alone timed out");
        assert.equal(t.rt_ms, null);
      } else {
        assert.equal(t.response, t.prompt, `prompt ${i} answered with its key`);
        assert.ok(t.rt_ms >= 100 && t.rt_ms < 2_000, `prompt ${i}: rt ${t.rt_ms} ms`);
      }
    });

    assert.deepEqual(trials[1].response, { cues: ["more", "little_more"] });

    const live = trials[2].response;
    assert.equal(live.success, true);
    // mid (0.4, 0.7, 0.5); More: -0.1, -0.1, +0.1; A little more, half a step (0.05) with
    // Table 7.1's signs as printed (the default): +, -, +.
    const theta = live.assistance.arbitration.theta;
    const expected = { theta1: 0.35, theta2: 0.55, theta3: 0.65 };
    for (const [key, value] of Object.entries(expected)) {
      assert.ok(Math.abs(theta[key] - value) < 1e-9, `${key}: ${theta[key]}, expected ${value}`);
    }
  } finally {
    await page.close();
    await server.stop();
  }
});
