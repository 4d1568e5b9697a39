// A participant completes the demo experiment in Debian's chromium, reloading in the middle;
// the export then holds exactly that participant's answers.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { arm6Trial, armTrial, driveTrial, gridTrial, pointRobotTrial, sipAndPuffTrial } from "./drivers.mjs";
import { REPO, exportFiles, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

async function currentTrial(page, notIndex) {
  const trial = page.getByTestId("trial");
  await trial.waitFor();
  if (notIndex !== undefined) {
    await page.waitForFunction(
      (i) => document.querySelector('[data-testid="trial"]')?.getAttribute("data-trial-index") !== String(i),
      notIndex,
    );
  }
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

const question = (page, id) => page.getByTestId(`question-${id}`);

const LIVE_DRIVERS = {
  "grid-world": (page, i) => gridTrial(page, i, /grid finished/),
  "point-robot-modes": (page, i) => pointRobotTrial(page, i, /point robot finished/),
  "continuous-world": (page, i) => driveTrial(page, i, /drive finished/),
  "continuous-world-dynamic": (page, i) => driveTrial(page, i, /inertia finished/),
  "robot-arm": (page, i) => armTrial(page, i, /arm finished/),
  "robot-arm-6dof": (page, i) => arm6Trial(page, i, /6-DoF arm finished/),
};

async function answerTrial(page, { type, index }, spec) {
  if (type === "point-robot-modes" && spec.input) {
    await sipAndPuffTrial(page, index);
    return;
  }
  if (type in LIVE_DRIVERS) {
    await LIVE_DRIVERS[type](page, index);
    return;
  }
  switch (type) {
    case "device-check":
      // No gamepad here: the check lets the participant go on with the keyboard.
      assert.equal(await page.getByTestId("device-signal").getAttribute("data-state"), "waiting");
      await page.getByRole("button", { name: "Continue with the keyboard" }).click();
      return;
    case "consent":
      await page.getByTestId("consent-agree").click();
      return;
    case "text-display":
      if (spec.continueWith === "anyKey") await page.keyboard.press("x");
      else await page.getByTestId("continue").click();
      return;
    case "image":
      await question(page, "robot_humanlike").locator("input[type=radio]").nth(3).check(); // point 4, "Agree"
      break;
    case "audio":
      await finishMedia(page);
      await question(page, "tone_pleasant").getByLabel("Yes", { exact: true }).check();
      break;
    case "video": {
      // The captions track (`captions`), served from the experiment's folder as WebVTT.
      const track = page.getByTestId("video-captions");
      assert.equal(await track.getAttribute("kind"), "captions");
      assert.equal(await track.getAttribute("srclang"), "en");
      const vtt = await page.request.get(new URL(await track.getAttribute("src"), page.url()).href);
      assert.equal(vtt.status(), 200);
      assert.match(vtt.headers()["content-type"], /^text\/vtt/);
      assert.match(await vtt.text(), /^WEBVTT/);
      await finishMedia(page);
      await question(page, "video_direction").getByRole("combobox").selectOption("Left to right");
      break;
    }
    case "survey":
      if (spec.questions.some((q) => q.id === "tlx_mental")) {
        await question(page, "tlx_mental").getByRole("slider").fill("70");
        // Five sliders untouched (requireMovement): the submit waits, naming the next one.
        assert.equal(await page.getByTestId("continue").isDisabled(), true);
        assert.match(await page.getByTestId("continue-hint").textContent(), /Physical demand.*4 more sliders/);
        await question(page, "tlx_physical").getByRole("slider").click(); // its current value, 50
        await question(page, "tlx_temporal").getByRole("slider").press("ArrowRight"); // 55
        for (const id of ["tlx_performance", "tlx_effort", "tlx_frustration"]) await question(page, id).getByRole("slider").fill("30");
        break;
      }
      // An untouched required slider keeps the submit disabled; once set, the other
      // required questions block submission, with the message at the question.
      assert.equal(await page.getByTestId("continue").isDisabled(), true);
      await question(page, "difficulty").getByRole("slider").press("Home");
      await page.getByTestId("continue").click();
      await question(page, "age").getByTestId("field-error").waitFor();
      await question(page, "age").getByRole("spinbutton").fill("41");
      await question(page, "hand").getByLabel("Left", { exact: true }).check();
      await question(page, "devices").getByLabel("Joystick", { exact: true }).check();
      await question(page, "devices").getByLabel("Sip-and-puff", { exact: true }).check();
      for (const [row, point] of [
        ["Robots are reliable.", 6],
        ["Robots are helpful.", 2],
      ]) {
        await question(page, "robot_trust")
          .locator("tr")
          .filter({ hasText: row })
          .locator("input[type=radio]")
          .nth(point - 1)
          .check();
      }
      await question(page, "difficulty").getByRole("slider").fill("3");
      break;
    case "post-experiment-questionnaire":
      for (const id of ["td1", "td2", "iwr1", "iwr2", "iwr3"]) {
        await question(page, id).locator("input[type=radio]").nth(4).check();
      }
      await question(page, "iwr4").getByRole("textbox").fill("Smooth.");
      break;
    default:
      throw new Error(`the demo has no ${type} trial`);
  }
  await page.getByTestId("continue").click();
}

async function specOf(url, page) {
  const stored = await page.evaluate(() => JSON.parse(localStorage.getItem("remotehri:demo") ?? "null"));
  const reply = await fetch(`${url}/api/sessions/${stored.session_id}`, { headers: { Authorization: `Bearer ${stored.token}` } });
  return { state: await reply.json(), sessionId: stored.session_id };
}

test("a participant completes the demo with a reload in the middle", async () => {
  const server = await startServer([DEMO], sqliteUrl());
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-participant&STUDY_ID=e2e-study&SESSION_ID=e2e-1`);
    const seen = [];
    let reloaded = false;
    let last;
    for (;;) {
      const code = page.getByTestId("completion-code");
      const trialOrDone = await Promise.race([
        page
          .getByTestId("trial")
          .waitFor()
          .then(() => "trial"),
        code.waitFor().then(() => "done"),
      ]);
      if (trialOrDone === "done") break;
      const trial = await currentTrial(page, last);
      const { state } = await specOf(server.url, page);
      if (state.status !== "active") break;
      assert.equal(state.trial.trial_index, trial.index);
      await page.getByTestId("progress").waitFor();
      assert.equal(await page.getByTestId("progress").getAttribute("aria-valuenow"), String(trial.index));
      if (trial.index === 4 && !reloaded) {
        reloaded = true;
        await page.reload();
        const again = await currentTrial(page);
        assert.deepEqual(again, trial, "a reload returns to the same trial");
      }
      seen.push(trial);
      await answerTrial(page, trial, state.trial.spec);
      last = trial.index;
      if (trial.index === state.trial_count - 1) break;
    }
    await page.getByTestId("completion-code").waitFor();
    assert.match(await page.getByTestId("completion-code").innerText(), /DEMO-2026/);
    assert.deepEqual(
      seen.map((t) => t.index),
      [...Array(18).keys()],
    );
    assert.ok(reloaded);

    const files = await exportFiles(server.url, "demo");
    const sessions = JSON.parse(files["sessions.json"]);
    const trials = JSON.parse(files["trials.json"]);
    assert.equal(sessions.length, 1);
    assert.equal(sessions[0].status, "completed");
    assert.equal(sessions[0].prolific_pid, "e2e-participant");
    assert.deepEqual(
      trials.map((t) => t.trial_index),
      [...Array(18).keys()],
    );
    assert.deepEqual(
      trials.map((t) => t.trial_type),
      seen.map((t) => t.type),
    );
    const by = (type, pred = () => true) => trials.filter((t) => t.trial_type === type && pred(t));
    assert.deepEqual(by("consent")[0].response, { agreed: true });
    assert.deepEqual(by("image")[0].response.answers, { robot_humanlike: 4 });
    assert.deepEqual(by("audio")[0].response.answers, { tone_pleasant: "Yes" });
    assert.equal(by("audio")[0].response.media.ended, true);
    assert.deepEqual(by("video")[0].response.answers, { video_direction: "Left to right" });
    const tlx = by("survey", (t) => "tlx_mental" in t.response.answers)[0].response.answers;
    assert.deepEqual(tlx, { tlx_mental: 70, tlx_physical: 50, tlx_temporal: 55, tlx_performance: 30, tlx_effort: 30, tlx_frustration: 30 });
    const about = by("survey", (t) => "age" in t.response.answers)[0].response.answers;
    assert.deepEqual(about, {
      age: 41,
      hand: "Left",
      devices: ["Joystick", "Sip-and-puff"],
      robot_trust: { reliable: 6, helpful: 2 },
      difficulty: 3,
    });
    const post = by("post-experiment-questionnaire")[0].response.answers;
    assert.deepEqual(post, { td1: 5, td2: 5, iwr1: 5, iwr2: 5, iwr3: 5, iwr4: "Smooth." });
    for (const t of trials) assert.ok(t.rt > 0, `rt of trial ${t.trial_index}`);
    const robots = trials.filter((t) => t.success !== null && t.success !== undefined);
    assert.deepEqual(
      robots.map((t) => [t.trial_type, t.success]),
      [
        ["grid-world", true],
        ["point-robot-modes", true],
        ["continuous-world", true],
        ["continuous-world-dynamic", true],
        ["robot-arm", true],
        ["robot-arm-6dof", true],
        ["point-robot-modes", true],
      ],
    );
    assert.deepEqual(by("device-check")[0].response, { detected: false, gamepad: null, settings: {}, restOffset: [], samples: 0 });
    const steps = JSON.parse(files["steps.json"]);
    for (const t of robots) {
      const ticks = steps.filter((s) => s.trial_index === t.trial_index).map((s) => s.tick);
      assert.deepEqual(
        ticks,
        [...Array(ticks.length).keys()].map((i) => i + 1),
        `contiguous ticks of ${t.trial_type}`,
      );
    }
  } finally {
    await page.close();
    await server.stop();
  }
});

test("a network failure shows a clear message, retries, and loses no answer", async () => {
  const database = sqliteUrl();
  let server = await startServer([DEMO], database);
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-offline`);
    await currentTrial(page);
    await page.getByTestId("consent-agree").click();
    const welcome = await currentTrial(page, 0);
    assert.equal(welcome.type, "text-display");
    await server.stop();
    await page.keyboard.press("x");
    const banner = page.getByTestId("network-error");
    await banner.waitFor();
    assert.match(await banner.innerText(), /answers are kept/i);
    server = await startServer([DEMO], database, server.port);
    await page.waitForFunction(() => document.querySelector('[data-testid="trial"]')?.getAttribute("data-trial-index") === "2", null, {
      timeout: 30_000,
    });
    await banner.waitFor({ state: "detached" });
    const trials = JSON.parse((await exportFiles(server.url, "demo"))["trials.json"]);
    assert.deepEqual(
      trials.map((t) => t.trial_index),
      [0, 1],
    );
  } finally {
    await page.close();
    await server.stop();
  }
});
