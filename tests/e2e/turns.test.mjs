// Shared control with the participant's own moves on screen, in Debian's chromium: a 6-DoF arm
// whose "Help me choose a mode" button asks for chapter 5's disambiguating mode, then a point
// robot taking turns with the participant (chapter 6), whose boundary and panel follow the turn.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, exportUntil, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";
import { hold, live, running } from "./drivers.mjs";

const FIXTURE = `${REPO}/tests/e2e/fixtures/turns.json`;
const SLUG = "turns-e2e";
const HUMAN_BLUE = [0x0b, 0x4f, 0xb3];
const AUTONOMY_RED = [0xc8, 0x1e, 0x1e];
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

/**
 * In the page: every line the turn shows, as it changes, and on every animation frame the
 * canvas host's `data-turn` with the colour of the boundary's pixel half way down its left edge.
 */
function watchTurns() {
  window.__turnsSeen = { texts: [], pixels: [] };
  const readText = () => {
    const text = document.querySelector('[data-testid="live-turn-text"]')?.textContent;
    const texts = window.__turnsSeen.texts;
    if (text && texts.at(-1) !== text) texts.push(text);
  };
  new MutationObserver(readText).observe(document, { subtree: true, childList: true, characterData: true });
  const readPixel = () => {
    requestAnimationFrame(readPixel);
    const canvas = document.querySelector('[data-testid="live-canvas"]');
    const turn = canvas?.parentElement?.getAttribute("data-turn");
    if (!turn || !canvas.width) return;
    const [r, g, b] = canvas.getContext("2d").getImageData(Math.round(3 * devicePixelRatio), Math.floor(canvas.height / 2), 1, 1).data;
    const pixels = window.__turnsSeen.pixels;
    const last = pixels.at(-1);
    if (!last || last.turn !== turn || last.rgb.join() !== [r, g, b].join()) pixels.push({ turn, rgb: [r, g, b] });
  };
  requestAnimationFrame(readPixel);
}

const near = (rgb, want) => rgb.every((c, i) => Math.abs(c - want[i]) <= 3);

/** Whether `items` has `wanted` in this order (others may come between). */
function inOrder(items, wanted) {
  let k = 0;
  for (const item of items) if (k < wanted.length && wanted[k].test(item)) k += 1;
  return k === wanted.length;
}

test("the mode request button switches the arm to the disambiguating mode, and the point robot's turns show on the boundary and in the panel", async () => {
  const server = await startServer([FIXTURE], sqliteUrl());
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  await page.addInitScript(watchTurns);
  try {
    await page.goto(`${server.url}/e/${SLUG}?PROLIFIC_PID=e2e-turns`);

    // The arm starts in the v_z mode; the request switches it to v_y, which tells the goals (left and right) apart.
    await running(page, 0);
    const mode = page.getByTestId("live-mode");
    assert.equal(await mode.getAttribute("data-mode-index"), "2");
    assert.match(await page.locator('[data-meaning="disambiguate"]').innerText(), /Enter\s+ask the robot for the mode that helps it most/);
    assert.equal(await page.getByTestId("live-turn").count(), 0, "no turn taking in this trial");
    const request = page.getByRole("button", { name: /Help me choose a mode/ });
    await request.click();
    await page.locator('[data-testid="live-mode"][data-mode-index="1"]').waitFor({ timeout: 5_000 });
    assert.match(await mode.innerText(), /^Y$/m, "the v_y mode's label");
    await page.getByTestId("live-done").waitFor({ timeout: 15_000 }); // the time limit
    await page.getByTestId("continue").and(page.locator(":enabled")).waitFor();
    await page.keyboard.press("x");

    // The point robot: a moment of ArrowRight, then idle until the robot has had its turn.
    await running(page, 1);
    const turnText = page.getByTestId("live-turn-text");
    await turnText.filter({ hasText: /^Your turn$/ }).waitFor();
    assert.equal(await turnText.getAttribute("aria-live"), "polite");
    assert.equal((await live(page)).turn, "human");
    assert.equal(await page.getByTestId("live-mode-request").count(), 0, "no mode request in this trial");
    const start = (await live(page)).snapshot.pose.x;
    await hold(page, "ArrowRight", (s, x0) => s.pose.x > x0 + 0.02, start); // until the robot has moved a little
    await page.waitForFunction(
      () => {
        const { texts } = window.__turnsSeen;
        return texts.length >= 2 && texts.at(-2) === "Robot's turn" && texts.at(-1) === "Your turn";
      },
      null,
      { timeout: 15_000 },
    );
    const { texts, pixels } = await page.evaluate(() => window.__turnsSeen);
    assert.ok(
      inOrder(texts, [/^Your turn$/, /^Robot's turn in 1\s+s$/, /^Robot's turn$/, /^Your turn$/]),
      `the panel said: ${texts.join(" | ")}`,
    );

    const of = (turn) => pixels.filter((p) => p.turn === turn).map((p) => p.rgb);
    assert.ok(
      of("human").length > 0 && of("human").every((rgb) => near(rgb, HUMAN_BLUE)),
      `blue in the participant's turn: ${JSON.stringify(of("human"))}`,
    );
    assert.ok(
      of("autonomy").length > 0 && of("autonomy").every((rgb) => near(rgb, AUTONOMY_RED)),
      `red in the robot's: ${JSON.stringify(of("autonomy"))}`,
    );
    const countdown = of("countdown");
    assert.ok(
      countdown.some((rgb) => rgb[0] > HUMAN_BLUE[0] + 3 && rgb[0] < AUTONOMY_RED[0] - 3),
      `between blue and red in the countdown: ${JSON.stringify(countdown)}`,
    );
    const reds = countdown.map((rgb) => rgb[0]);
    assert.deepEqual(
      reds,
      [...reds].sort((a, b) => a - b),
      "the countdown goes towards red",
    );
    assert.ok(
      inOrder(
        pixels.map((p) => p.turn),
        [/^human$/, /^countdown$/, /^autonomy$/, /^human$/],
      ),
      "the boundary follows the turn",
    );
    assert.equal((await live(page)).turn, "human");
    assert.deepEqual(errors, []);

    const assistance = (s) => (typeof s.assistance === "string" ? JSON.parse(s.assistance) : s.assistance) ?? {};
    const requestsIn = (files) => JSON.parse(files["steps.json"]).filter((s) => s.trial_index === 0 && assistance(s).disambiguation);
    // The server stores logged steps in batches: export until the request is there.
    const requests = requestsIn(await exportUntil(server.url, SLUG, "json", (files) => requestsIn(files).length > 0));
    assert.equal(requests.length, 1, "one click, one request");
    assert.equal(assistance(requests[0]).disambiguation.mode, 1);
  } finally {
    await page.close();
    await server.stop();
  }
});
