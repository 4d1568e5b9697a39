// Issue 13 at a laptop's 1280x800: each live trial's key list and the video's Continue are in
// view without scrolling. Each trial of the demo runs first in an experiment of its own (a
// replica served beside the demo, its media from the demo's folder), so no driving is needed.
import assert from "node:assert/strict";
import { mkdtempSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";
import { REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
const VIEWPORT = { width: 1280, height: 800 };
const demo = JSON.parse(readFileSync(DEMO, "utf8"));
const demoTrials = demo.blocks.flatMap((b) => [...(b.preTrials ?? []), ...b.trials, ...(b.postTrials ?? [])]);
const LIVE = ["grid-world", "point-robot-modes", "continuous-world", "continuous-world-dynamic", "robot-arm", "robot-arm-6dof"];

/** One replica per trial kind: the demo's trial alone, its relative media under /files/demo/. */
function replicas() {
  const folder = mkdtempSync(join(tmpdir(), "fold-e2e-"));
  const wanted = [...LIVE, "video"];
  // The demo's sip-and-puff robot is its last point-robot-modes trial.
  const picked = wanted.map((kind) => [kind, demoTrials.find((t) => t.stimulusType === kind)]);
  picked.push(["sip-and-puff", demoTrials.filter((t) => t.stimulusType === "point-robot-modes").at(-1)]);
  return picked.map(([kind, trial]) => {
    const slug = `fold-${kind}`;
    const copy = structuredClone(trial);
    for (const key of ["src", "captions"]) if (copy[key]) copy[key] = `/files/demo/${copy[key]}`;
    const path = join(folder, `${slug}.json`);
    writeFileSync(path, JSON.stringify({ experimentName: `Fold ${kind}`, slug, requiredInput: [], blocks: [{ trials: [copy] }] }));
    return { kind, slug, path };
  });
}

let browser;
let server;
let experiments;

before(async () => {
  experiments = replicas();
  browser = await launchBrowser();
  server = await startServer([DEMO, ...experiments.map((e) => e.path)], sqliteUrl());
});
after(async () => {
  await browser?.close();
  await server?.stop();
});

const problems = [];

/** Notes (all of them, for one report) an element not wholly inside the unscrolled viewport. */
async function assertInView(page, testId, what) {
  const box = await page.getByTestId(testId).boundingBox();
  const scrolled = await page.evaluate(() => window.scrollY);
  if (!box) problems.push(`${what}: no box`);
  else if (scrolled !== 0) problems.push(`${what}: the page scrolled to ${scrolled}`);
  else if (box.x < 0 || box.y < 0 || box.x + box.width > VIEWPORT.width || box.y + box.height > VIEWPORT.height) {
    problems.push(`${what}: outside the 1280x800 viewport ${JSON.stringify(box)}`);
  }
}

test("live trials' key lists and the video's Continue are above the fold at 1280x800", async () => {
  const page = await browser.newPage({ viewport: VIEWPORT });
  try {
    for (const { kind, slug } of experiments) {
      await page.goto(`${server.url}/e/${slug}?PROLIFIC_PID=fold-${kind}`);
      if (kind === "video") {
        await page.getByTestId("stimulus-video").waitFor();
        await page.waitForFunction(() => document.querySelector("video").readyState >= 1);
        await assertInView(page, "continue", "the video's Continue");
        await assertInView(page, "stimulus-video", "the video");
        // Its captions (the demo's robot.vtt) load as the showing, default track.
        const track = await page.waitForFunction(() => {
          const t = document.querySelector("video").textTracks[0];
          return t?.cues && t.cues.length > 0 ? { mode: t.mode, kind: t.kind, text: t.cues[0].text } : null;
        });
        assert.deepEqual(await track.jsonValue(), { mode: "showing", kind: "captions", text: "[A square moves across the screen.]" });
      } else {
        await page.getByTestId("live-canvas").waitFor();
        await page.locator("[data-testid=live-trial][data-live-status=running]").waitFor();
        await assertInView(page, "live-keys", `the ${kind} key list`);
        await assertInView(page, "live-canvas", `the ${kind} world`);
      }
    }
  } finally {
    await page.close();
  }
  assert.deepEqual(problems, []);
});
