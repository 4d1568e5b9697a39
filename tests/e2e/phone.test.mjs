// Issue 13 on a phone: a study that needs a keyboard says so on its first page, before the
// participant invests time, and lets one with a keyboard attached go on.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
let browser;
let server;

before(async () => {
  browser = await launchBrowser();
  server = await startServer([DEMO], sqliteUrl());
});
after(async () => {
  await browser?.close();
  await server?.stop();
});

test("a touch-only phone is told the demo needs a keyboard, and may go on", async () => {
  const context = await browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });
  const page = await context.newPage();
  try {
    assert.equal(await page.evaluate(() => matchMedia("(any-pointer: fine)").matches), false);
    await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-phone`);
    const notice = page.getByTestId("input-notice");
    await notice.waitFor();
    assert.equal((await notice.locator("h1").textContent()).trim(), "This study needs a keyboard");
    assert.equal(await page.getByTestId("trial").count(), 0);
    await page.getByTestId("input-notice-continue").tap();
    await page.getByTestId("trial").waitFor();
    // Once chosen, a reload goes straight to the study.
    await page.reload();
    await page.getByTestId("trial").waitFor();
    assert.equal(await notice.count(), 0);
  } finally {
    await context.close();
  }
});

test("a computer gets no notice", async () => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  try {
    await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-desktop`);
    await page.getByTestId("trial").waitFor();
    assert.equal(await page.getByTestId("input-notice").count(), 0);
  } finally {
    await page.close();
  }
});
