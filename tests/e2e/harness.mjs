// Shared by the browser tests: a real `remotehri serve` process and Debian's chromium.
import { spawn } from "node:child_process";
import { mkdtempSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { chromium } from "playwright-core";

export const REPO = resolve(import.meta.dirname, "..", "..");
export const ADMIN_TOKEN = "e2e-admin-token-0123456789abcdef";

export function freePort() {
  return new Promise((ok, fail) => {
    const probe = createServer();
    probe.once("error", fail);
    probe.listen(0, "127.0.0.1", () => {
      const { port } = probe.address();
      probe.close(() => ok(port));
    });
  });
}

export function sqliteUrl() {
  return `sqlite:///${join(mkdtempSync(join(tmpdir(), "remotehri-e2e-")), "e2e.sqlite3")}`;
}

/** Start `remotehri serve` on loopback and wait until /api/health answers. */
export async function startServer(experiments, database, port) {
  port ??= await freePort();
  const child = spawn(join(REPO, ".venv", "bin", "remotehri"), ["serve", ...experiments, "--port", String(port), "--database", database], {
    cwd: REPO,
    env: { ...process.env, REMOTEHRI_ADMIN_TOKEN: ADMIN_TOKEN },
    stdio: ["ignore", "pipe", "pipe"],
  });
  let output = "";
  child.stdout.on("data", (d) => {
    output += d;
  });
  child.stderr.on("data", (d) => {
    output += d;
  });
  const url = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + 30_000;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new Error(`server exited ${child.exitCode}:\n${output}`);
    try {
      const reply = await fetch(`${url}/api/health`);
      if (reply.ok) return { url, port, child, output: () => output, stop: () => stop(child) };
    } catch {
      /* not up yet */
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  await stop(child);
  throw new Error(`server did not come up:\n${output}`);
}

function stop(child) {
  return new Promise((ok) => {
    if (child.exitCode !== null) return ok();
    child.once("exit", () => ok());
    child.kill("SIGTERM");
    setTimeout(() => child.kill("SIGKILL"), 5000).unref();
  });
}

export async function launchBrowser() {
  return chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--no-first-run",
      "--disable-quic",
      "--autoplay-policy=no-user-gesture-required",
    ],
  });
}

/** Download an export (zip) and return its files as text, keyed by name. */
export async function exportFiles(url, slug, format = "json") {
  const reply = await fetch(`${url}/api/admin/experiments/${slug}/export?format=${format}`, {
    headers: { Authorization: `Bearer ${ADMIN_TOKEN}` },
  });
  if (!reply.ok) throw new Error(`export failed: ${reply.status} ${await reply.text()}`);
  return unzip(Buffer.from(await reply.arrayBuffer()));
}

/**
 * Exports until `ready(files)` holds (the server stores a live trial's steps in batches, about
 * every half second), each export right after the last; throws after `timeout` ms.
 */
export async function exportUntil(url, slug, format, ready, timeout = 10_000) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const files = await exportFiles(url, slug, format);
    if (ready(files)) return files;
    if (Date.now() > deadline) throw new Error(`the export of ${slug} was not ready after ${timeout} ms`);
  }
}

// A minimal reader of the zip files the server writes (deflate or stored entries).
import { inflateRawSync } from "node:zlib";
function unzip(buffer) {
  const files = {};
  let end = buffer.length - 22;
  while (buffer.readUInt32LE(end) !== 0x06054b50) end -= 1;
  let offset = buffer.readUInt32LE(end + 16);
  const count = buffer.readUInt16LE(end + 10);
  for (let i = 0; i < count; i += 1) {
    const method = buffer.readUInt16LE(offset + 10);
    const size = buffer.readUInt32LE(offset + 20);
    const nameLength = buffer.readUInt16LE(offset + 28);
    const extra = buffer.readUInt16LE(offset + 30);
    const comment = buffer.readUInt16LE(offset + 32);
    const local = buffer.readUInt32LE(offset + 42);
    const name = buffer.toString("utf8", offset + 46, offset + 46 + nameLength);
    const dataStart = local + 30 + buffer.readUInt16LE(local + 26) + buffer.readUInt16LE(local + 28);
    const data = buffer.subarray(dataStart, dataStart + size);
    files[name] = (method === 8 ? inflateRawSync(data) : data).toString("utf8");
    offset += 46 + nameLength + extra + comment;
  }
  return files;
}
