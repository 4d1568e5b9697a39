// Shared control on the participant's screen, in Debian's chromium: a point robot driven
// towards the mug with the chapter 5 blending, whose assistance panel shows alpha rising and
// the mug as the inferred goal, then a 6-DoF arm whose panel follows the held key to the box.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";
import { finish, live, running } from "./drivers.mjs";

const FIXTURE = `${REPO}/tests/e2e/fixtures/assisted.json`;
const SLUG = "assisted-e2e";
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

/**
 * In the page: the most the alpha meter showed and every goal the panel named, as they
 * change (the panel goes with the end of the trial, before the test could look again).
 */
function watchAssistancePanel() {
  window.__assistanceSeen = { maxAlpha: -1, goals: [] };
  const read = () => {
    const seen = window.__assistanceSeen;
    const meter = document.querySelector('[data-testid="live-assistance-alpha"]');
    if (meter) seen.maxAlpha = Math.max(seen.maxAlpha, Number(meter.getAttribute("aria-valuenow")));
    const goal = document.querySelector('[data-testid="live-assistance-goal"] strong')?.textContent;
    if (goal && seen.goals.at(-1) !== goal) seen.goals.push(goal);
  };
  new MutationObserver(read).observe(document, { subtree: true, childList: true, attributes: true, characterData: true });
}

const seen = (page) => page.evaluate(() => window.__assistanceSeen);
const shownGoal = (page) => page.getByTestId("live-assistance-goal").locator("strong");

test("the assistance panel shows alpha and the inferred goal of a point robot and a 6-DoF arm", async () => {
  const server = await startServer([FIXTURE], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  await page.addInitScript(watchAssistancePanel);
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-assisted`);

    // The point robot: ArrowRight, level with the mug, until the goal.
    await running(page, 0);
    const panel = page.getByTestId("live-assistance");
    await panel.waitFor();
    assert.match(await panel.innerText(), /Robot assistance/);
    const welcome = await live(page);
    assert.deepEqual(welcome.assistanceConfig.arbitration.rho, { rho1: 0.6, rho2: 0.7, rho3: 0.7 });
    await page.keyboard.down("ArrowRight");
    try {
      await page.getByTestId("live-done").waitFor({ timeout: 15_000 });
    } finally {
      await page.keyboard.up("ArrowRight");
    }
    const point = await seen(page);
    assert.ok(point.maxAlpha > 0, `the meter went above 0 % (at most ${point.maxAlpha} %)`);
    assert.equal(point.goals.at(-1), "mug", `the panel named the mug last (named: ${point.goals.join(", ")})`);
    const last = (await live(page)).assistance;
    assert.equal(last.inferred_goal, 0);
    assert.ok(Math.abs(last.belief.reduce((a, b) => a + b, 0) - 1) < 1e-4, `the belief sums to 1: ${last.belief}`);
    await finish(page, /Assisted point robot finished/);

    // The 6-DoF arm: towards the box (ArrowDown: -y). With a uniform belief the panel names the first goal, the mug.
    await page.evaluate(() => {
      window.__assistanceSeen = { maxAlpha: -1, goals: [] };
    });
    await running(page, 1);
    await panel.waitFor();
    assert.match(await page.getByTestId("live-mode").innerText(), /Translation/);
    await page.keyboard.down("ArrowDown");
    try {
      await shownGoal(page).filter({ hasText: /^box$/ }).waitFor({ timeout: 10_000 });
    } finally {
      await page.keyboard.up("ArrowDown");
    }
    const arm = await live(page);
    assert.equal(arm.assistance.inferred_goal, 1, `the robot infers the box: ${JSON.stringify(arm.assistance)}`);
    assert.match(await page.getByTestId("live-assistance-goal").innerText(), /Inferred goal: box \(p = \d+\s%\)/);
    assert.deepEqual(errors, []);
  } finally {
    await page.close();
    await server.stop();
  }
});
