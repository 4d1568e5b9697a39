// Input-to-render latency of a live trial in Debian's chromium over loopback.
//
//     node benchmarks/live_latency.mjs [--seconds 5] [--hz 60]
//
// Serves a point-robot-modes trial with `remotehri serve` (temporary SQLite database), opens
// it in headless chromium, and holds arrow keys for --seconds (right, then left, ...; every
// change and every 100 ms heartbeat is one input message). The client records, for each
// input `seq`, the time from sending it to the first drawn animation frame whose newest
// snapshot has `ack >= seq` (window.__remotehriLatency), and to the first frame drawn only
// from such snapshots, i.e. after interpolation (window.__remotehriLatencyFull). Prints a
// table of n, p50, p90, p99 and max in milliseconds; exits 1 if no sample was taken.
import { mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { parseArgs } from "node:util";
import { launchBrowser, sqliteUrl, startServer } from "../tests/e2e/harness.mjs";

const { values } = parseArgs({ options: { seconds: { type: "string", default: "5" }, hz: { type: "string", default: "60" } } });
const seconds = Number(values.seconds);
const hz = Number(values.hz);

const experiment = {
  experimentName: "Live latency benchmark",
  slug: "live-latency",
  resumePolicy: "resume",
  blocks: [
    {
      blockName: "bench",
      trials: [
        {
          stimulusType: "point-robot-modes",
          fps: hz,
          workspaceWidth: 4,
          workspaceHeight: 4,
          start: { x: 2, y: 2, theta: 0 },
          goals: [{ x: 3.8, y: 3.8, theta: 0 }],
          positionThreshold: 0.05,
          maxLinearSpeed: 0.2,
          timeLimit: null,
        },
      ],
    },
  ],
};

function percentile(sorted, q) {
  if (!sorted.length) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

function row(name, samples) {
  const s = [...samples].sort((a, b) => a - b);
  const f = (v) => (Number.isFinite(v) ? v.toFixed(1) : "-").padStart(7);
  return `| ${name.padEnd(28)} | ${String(s.length).padStart(5)} | ${f(percentile(s, 0.5))} | ${f(percentile(s, 0.9))} | ${f(percentile(s, 0.99))} | ${f(s.at(-1))} |`;
}

const folder = mkdtempSync(join(tmpdir(), "remotehri-latency-"));
const file = join(folder, "latency.json");
writeFileSync(file, JSON.stringify(experiment));
const server = await startServer([file], sqliteUrl());
const browser = await launchBrowser();
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  await page.goto(`${server.url}/e/live-latency?PROLIFIC_PID=bench`);
  await page.waitForFunction(
    () => document.querySelector('[data-testid="live-trial"]')?.getAttribute("data-live-status") === "running",
    null,
    { timeout: 20_000 },
  );
  await page.waitForTimeout(500);
  await page.evaluate(() => {
    window.__remotehriLatency.length = 0;
    window.__remotehriLatencyFull.length = 0;
  });
  const frames = await page.evaluate(
    () =>
      new Promise((resolve) => {
        let n = 0;
        const start = performance.now();
        const tick = () => {
          n += 1;
          if (performance.now() - start < 1000) requestAnimationFrame(tick);
          else resolve(n);
        };
        requestAnimationFrame(tick);
      }),
  );
  const end = Date.now() + seconds * 1000;
  let key = "ArrowRight";
  while (Date.now() < end) {
    await page.keyboard.down(key);
    await page.waitForTimeout(Math.min(1000, Math.max(0, end - Date.now())));
    await page.keyboard.up(key);
    key = key === "ArrowRight" ? "ArrowLeft" : "ArrowRight";
  }
  await page.waitForTimeout(300);
  const { first, full } = await page.evaluate(() => ({ first: window.__remotehriLatency, full: window.__remotehriLatencyFull }));
  console.log(
    `live input-to-render latency: point-robot-modes at ${hz} Hz, ${seconds} s of held keys, chromium ${browser.version()} headless, loopback; ${frames} animation frames/s`,
  );
  console.log("");
  console.log("| latency (ms)                 |     n |     p50 |     p90 |     p99 |     max |");
  console.log("| ---------------------------- | ----: | ------: | ------: | ------: | ------: |");
  console.log(row("input -> first frame", first));
  console.log(row("input -> interpolated frame", full));
  failed = first.length === 0;
} finally {
  await browser.close();
  await server.stop();
}
process.exit(failed ? 1 : 0);
