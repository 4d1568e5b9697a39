// The security headers against the real client in Debian's chromium: a participant goes
// through the demo's first trials (researcher HTML with a styled picture, the image, audio and
// video from /files/, the surveys, the first live trial over the websocket) and the browser
// reports no Content-Security-Policy violation and no policy error in the console, and asks
// the server for nothing it does not have.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { gridTrial } from "./drivers.mjs";
import { REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

/** Records every `securitypolicyviolation` of the page, from its first script on. */
function recordViolations() {
  window.__violations = [];
  document.addEventListener("securitypolicyviolation", (e) => {
    window.__violations.push({ directive: e.violatedDirective, blocked: e.blockedURI, sample: e.sample, source: e.sourceFile });
  });
}

async function trialOf(page, notIndex) {
  await page.waitForFunction((i) => {
    const trial = document.querySelector('[data-testid="trial"]');
    return trial && trial.getAttribute("data-trial-index") !== String(i);
  }, notIndex);
  const trial = page.getByTestId("trial");
  return { index: Number(await trial.getAttribute("data-trial-index")), type: await trial.getAttribute("data-trial-type") };
}

async function finishMedia(page) {
  // Headless chromium has no speakers: jump each media element to its end so "ended" fires.
  await page.waitForFunction(() => [...document.querySelectorAll("audio, video")].every((m) => m.readyState >= 1));
  await page.evaluate(() => {
    for (const m of document.querySelectorAll("audio, video")) {
      m.muted = true;
      m.currentTime = m.duration;
      void m.play().catch(() => {});
    }
  });
  await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
}

/** Waits until every picture of the trial has loaded (a blocked one never would). */
async function pictures(page) {
  await page.waitForFunction(() => [...document.querySelectorAll("img")].every((i) => i.complete && i.naturalWidth > 0));
}

const question = (page, id) => page.getByTestId(`question-${id}`);

/** Answers one of the demo's passive trials; true once it was the first live one (done). */
async function answer(page, { type, index }) {
  switch (type) {
    case "consent":
      await page.getByTestId("consent-agree").click();
      return false;
    case "text-display":
      await pictures(page); // the welcome's <img style="…"> from the experiment's media
      break;
    case "image":
      await pictures(page);
      await question(page, "robot_humanlike").locator("input[type=radio]").nth(3).check();
      break;
    case "audio":
      await finishMedia(page);
      await question(page, "tone_pleasant").getByLabel("Yes", { exact: true }).check();
      break;
    case "video":
      await finishMedia(page);
      await question(page, "video_direction").getByRole("combobox").selectOption("Left to right");
      break;
    case "survey":
      if (await question(page, "tlx_mental").count()) {
        // Every required slider must be moved or set (requireMovement).
        for (const slider of await page.getByRole("slider").all()) await slider.fill("70");
        break;
      }
      await question(page, "age").getByRole("spinbutton").fill("41");
      await question(page, "hand").getByLabel("Left", { exact: true }).check();
      await question(page, "devices").getByLabel("Joystick", { exact: true }).check();
      for (const row of ["Robots are reliable.", "Robots are helpful."]) {
        await question(page, "robot_trust").locator("tr").filter({ hasText: row }).locator("input[type=radio]").nth(3).check();
      }
      await question(page, "difficulty").getByRole("slider").fill("3");
      break;
    case "grid-world":
      await gridTrial(page, index, /grid finished/);
      return true;
    default:
      throw new Error(`the demo's first trials have no ${type} trial`);
  }
  await page.getByTestId("continue").click();
  return false;
}

test("the demo's first trials run under the security headers with no policy violation", async () => {
  const server = await startServer([DEMO], sqliteUrl());
  const page = await browser.newPage();
  const policyMessages = [];
  page.on("console", (message) => {
    if (/Content.Security.Policy|Permissions.Policy|Refused to/i.test(message.text())) policyMessages.push(message.text());
  });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  // Nothing the page asks its server for is missing (a favicon included).
  const failed = [];
  page.on("response", (response) => {
    if (response.status() >= 400 && response.url().startsWith(server.url)) failed.push(`${response.status()} ${response.url()}`);
  });
  await page.addInitScript(recordViolations);
  try {
    const reply = await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-csp&STUDY_ID=s&SESSION_ID=1`);
    const headers = reply.headers();
    assert.match(headers["content-security-policy"], /script-src 'self';/);
    assert.equal(headers["x-frame-options"], "DENY");
    // The Gamepad API (joysticks, sip-and-puff, switches) is not blocked by the Permissions-Policy.
    assert.equal(await page.evaluate(() => Array.isArray([...navigator.getGamepads()])), true);

    const seen = [];
    let last;
    for (;;) {
      const trial = await trialOf(page, last);
      seen.push(trial.type);
      if (await answer(page, trial)) break;
      last = trial.index;
      assert.ok(seen.length < 12, `the grid world came within the first trials: ${seen}`);
    }
    for (const type of ["consent", "text-display", "image", "audio", "video", "survey", "grid-world"]) {
      assert.ok(seen.includes(type), `a ${type} trial was run: ${seen}`);
    }
    assert.deepEqual(await page.evaluate(() => window.__violations), []);
    assert.deepEqual(policyMessages, []);
    assert.deepEqual(errors, []);
    assert.deepEqual(failed, []);
    // Headless chromium asks for no favicon, a person's browser does: the page names its own.
    const icon = await page.evaluate(() => document.querySelector("link[rel=icon]")?.href);
    assert.ok(icon, "the page names its icon");
    const iconReply = await page.request.get(icon);
    assert.equal(iconReply.status(), 200);
    assert.match(iconReply.headers()["content-type"], /^image\/svg\+xml/);
  } finally {
    await page.close();
    await server.stop();
  }
});
