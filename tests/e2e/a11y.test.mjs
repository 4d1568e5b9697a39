// Issue 13 in a real browser: the demo's first page has exactly one h1, and the focus ring's
// colour as chromium computes it meets 3:1 against the page.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

function ratio(a, b) {
  const lum = (rgb) => {
    const [r, g, b2] = rgb
      .match(/\d+/g)
      .slice(0, 3)
      .map(Number)
      .map((c) => {
        const s = c / 255;
        return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
      });
    return 0.2126 * r + 0.7152 * g + 0.0722 * b2;
  };
  const [hi, lo] = [lum(a), lum(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
}

test("the first page has one h1 and a focus ring of 3:1", async () => {
  const server = await startServer([DEMO], sqliteUrl());
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/e/demo?PROLIFIC_PID=e2e-a11y`);
    await page.getByTestId("trial").waitFor();
    const headings = await page.locator("h1").allTextContents();
    assert.equal(headings.length, 1, `h1s: ${JSON.stringify(headings)}`);
    assert.notEqual(headings[0].trim(), "");

    const button = page.locator("button").first();
    await button.focus();
    await page.keyboard.press("Shift+Tab");
    await page.keyboard.press("Tab"); // keyboard focus, so :focus-visible applies
    const { style, outline, background } = await page.evaluate(() => ({
      style: getComputedStyle(document.activeElement).outlineStyle,
      outline: getComputedStyle(document.activeElement).outlineColor,
      background: getComputedStyle(document.body).backgroundColor,
    }));
    assert.equal(style, "solid", "the focused element shows its ring");
    assert.ok(ratio(outline, background) >= 3, `focus ring ${outline} on ${background}: ${ratio(outline, background).toFixed(2)}:1`);
  } finally {
    await page.close();
    await server.stop();
  }
});
