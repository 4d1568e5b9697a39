// The start page `/` in a real browser: the demo (`allowAnonymous: true`, what `make serve`
// opens at http://127.0.0.1:8000) starts for a visitor without a participant id; an experiment
// that does not allow it asks that visitor for their invitation's link and makes no session,
// while its invitation's link (with PROLIFIC_PID) still starts it from `/`.
import assert from "node:assert/strict";
import { mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";
import { ADMIN_TOKEN, REPO, launchBrowser, sqliteUrl, startServer } from "./harness.mjs";

const DEMO = `${REPO}/experiments/demo/Experiment.json`;
let browser;

before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  await browser?.close();
});

async function sessions(server, slug) {
  const reply = await fetch(`${server.url}/api/admin/experiments/${slug}/sessions`, {
    headers: { Authorization: `Bearer ${ADMIN_TOKEN}` },
  });
  assert.equal(reply.status, 200);
  return reply.json();
}

test("the demo starts at / without a participant id", async () => {
  const server = await startServer([DEMO], sqliteUrl());
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/`);
    await page.getByTestId("trial").waitFor();
    assert.equal(new URL(page.url()).pathname, "/e/demo");
    assert.equal((await sessions(server, "demo")).length, 1);
    // The per-experiment prefix of RemoteHRI's endpoints is a page of the experiment too.
    await page.goto(`${server.url}/x/demo/`);
    await page.getByTestId("trial").waitFor();
    const cookies = await page.context().cookies();
    assert.equal(cookies.find((c) => c.name === "remotehri_experiment")?.value, "demo");
  } finally {
    await page.close();
    await server.stop();
  }
});

test("an experiment without allowAnonymous starts nothing at / without a participant id", async () => {
  const folder = mkdtempSync(join(tmpdir(), "remotehri-e2e-root-"));
  const file = join(folder, "Experiment.json");
  writeFileSync(
    file,
    JSON.stringify({
      experimentName: "Invited only",
      slug: "invited",
      blocks: [{ trials: [{ stimulusType: "text-display", text: "<p>Hello</p>" }] }],
    }),
  );
  const server = await startServer([file], sqliteUrl());
  const page = await browser.newPage();
  try {
    await page.goto(`${server.url}/`);
    const notice = page.getByTestId("invitation-needed");
    await notice.waitFor();
    assert.match(await notice.textContent(), /open the link from your study invitation/);
    assert.equal(new URL(page.url()).pathname, "/");
    assert.deepEqual(await sessions(server, "invited"), []);

    await page.goto(`${server.url}/?PROLIFIC_PID=e2e-root`);
    await page.getByTestId("trial").waitFor();
    assert.equal(new URL(page.url()).pathname, "/e/invited");
    const made = await sessions(server, "invited");
    assert.equal(made.length, 1);
  } finally {
    await page.close();
    await server.stop();
  }
});
