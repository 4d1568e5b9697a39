// Closed-loop virtual participants against one server; prints one JSON report to stdout.
//
//   node benchmarks/load/participants.mjs CONFIG.json      (or the config as JSON on stdin)
//
// Each virtual user runs participants one after the other; each participant has its own cookie
// jar, its own keep-alive connection (an http.Agent with one socket) and, with
// `source_addresses`, its own loopback source address (127.1.x.y), as separate browsers would.
// A participant sends its next request as soon as the previous one answered. Flows:
//
// - "legacy": what RemoteHRI's React client sends (client/src/Content.js of argallab/RemoteHRI):
//   GET /getExperimentName, GET /startExperiment?&s=..&a=..&r=..&h=.., POST /getNextStimulus {},
//   then per trial: for a continuous-world its `batches` key-press batches ({answer: events,
//   dumpQuery: true}: full ones of 101 events and the final flush; default 2), then the answer
//   ({...answer, clockTime, latency, answer}) whose reply is the next stimulus, until "Done";
//   then GET /endExperiment.
// - "native": this server's participant API as `remotehri simulate` drives it
//   (server/simulate/bots.py): POST /api/experiments/{slug}/sessions, GET /api/sessions/{id}, then
//   per trial POST /api/sessions/{id}/results (the response from `answers[trial_id]`) and GET
//   /api/sessions/{id}, until the session is no longer active.
//
// Config: {base_url, flow, concurrency, seconds | participants, warmup_s, batches, slug,
// answers, source_addresses, timeout_s, seed}. With `seconds` the run lasts warmup_s + seconds and only
// requests that complete in the last `seconds` are counted; at the end no new request is sent
// and the ones in flight are awaited. With `participants` that many run to the end, all counted.
// No participant retries anything: any non-2xx answer or transport error fails it (and is
// reported), so the verification afterwards sees exactly what was acknowledged.

import http from "node:http";
import { readFileSync } from "node:fs";
import { performance } from "node:perf_hooks";

const CONTINUOUS_BATCH = 101; // the client posts a batch once it holds more than 100 events

function readConfig() {
  const source = process.argv[2] ? readFileSync(process.argv[2], "utf8") : readFileSync(0, "utf8");
  const config = JSON.parse(source);
  for (const key of ["base_url", "flow", "concurrency"]) {
    if (config[key] === undefined) throw new Error(`config: "${key}" is missing`);
  }
  if (!["legacy", "native"].includes(config.flow)) {
    throw new Error(`config.flow: expected "legacy" or "native", got ${JSON.stringify(config.flow)}`);
  }
  if ((config.seconds === undefined) === (config.participants === undefined)) {
    throw new Error('config: give exactly one of "seconds" and "participants"');
  }
  if (config.flow === "native" && (!config.slug || typeof config.answers !== "object")) {
    throw new Error('config: the native flow needs "slug" and "answers" (trial_id -> response)');
  }
  return {
    warmup_s: 0,
    batches: 2,
    source_addresses: false,
    timeout_s: 30,
    seed: 1,
    ...config,
  };
}

/** A small seeded generator (mulberry32): the same participant sends the same answers. */
function random(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

class Failure extends Error {}

class Stats {
  constructor() {
    this.samples = new Map(); // endpoint -> latencies (ms) completed inside the window
    this.errors = new Map(); // "endpoint status" -> count
    this.failures = [];
    this.connects = []; // TCP connect times (ms) of new connections, inside the window
    this.total = 0; // every completed request, the warm-up included
    this.windowStart = Infinity;
    this.windowEnd = Infinity;
  }
  record(endpoint, startedAt, endedAt) {
    this.total += 1;
    if (endedAt < this.windowStart || endedAt > this.windowEnd) return;
    let list = this.samples.get(endpoint);
    if (!list) {
      list = [];
      this.samples.set(endpoint, list);
    }
    list.push(endedAt - startedAt);
  }
  connected(startedAt, endedAt) {
    if (endedAt >= this.windowStart && endedAt <= this.windowEnd) {
      this.connects.push(endedAt - startedAt);
    }
  }
  error(endpoint, what, detail) {
    const key = `${endpoint} ${what}`;
    this.errors.set(key, (this.errors.get(key) ?? 0) + 1);
    if (this.failures.length < 20) this.failures.push(`${key}: ${detail}`.slice(0, 400));
  }
}

/** One participant's browser: a cookie jar and one keep-alive connection. */
class Browser {
  constructor(config, stats, index) {
    const url = new URL(config.base_url);
    this.host = url.hostname;
    this.port = Number(url.port);
    this.timeoutMs = config.timeout_s * 1000;
    this.stats = stats;
    this.cookies = new Map();
    this.headers = {};
    const options = { keepAlive: true, maxSockets: 1 };
    if (config.source_addresses) {
      const n = (index % 65000) + 1; // all of 127.0.0.0/8 is loopback on Linux
      options.localAddress = `127.1.${n >> 8}.${n & 255}`;
    }
    this.agent = new http.Agent(options);
  }
  close() {
    this.agent.destroy();
  }
  keepCookies(setCookie) {
    for (const line of setCookie ?? []) {
      const [pair, ...attributes] = line.split(";");
      const eq = pair.indexOf("=");
      const name = pair.slice(0, eq).trim();
      const value = pair.slice(eq + 1).trim();
      const expired = attributes.some((a) => /^\s*max-age\s*=\s*(0|-)/i.test(a));
      if (expired || value === "" || value === '""') this.cookies.delete(name);
      else this.cookies.set(name, value);
    }
  }
  /** The parsed JSON answer of one request; a non-2xx answer or a transport error fails. */
  request(endpoint, method, path, body) {
    const payload = body === undefined ? undefined : JSON.stringify(body);
    const headers = { Accept: "application/json", ...this.headers };
    if (payload !== undefined) {
      headers["Content-Type"] = "application/json";
      headers["Content-Length"] = Buffer.byteLength(payload);
    }
    if (this.cookies.size) {
      headers.Cookie = [...this.cookies].map(([k, v]) => `${k}=${v}`).join("; ");
    }
    return new Promise((resolve, reject) => {
      const startedAt = performance.now();
      const request = http.request({ host: this.host, port: this.port, method, path, headers, agent: this.agent }, (response) => {
        const chunks = [];
        response.on("data", (chunk) => chunks.push(chunk));
        response.on("error", (error) => {
          this.stats.error(endpoint, "transport", error.message);
          reject(new Failure(`${method} ${path}: ${error.message}`));
        });
        response.on("end", () => {
          const endedAt = performance.now();
          const text = Buffer.concat(chunks).toString("utf8");
          const status = response.statusCode;
          if (status < 200 || status >= 300) {
            this.stats.error(endpoint, String(status), text);
            reject(new Failure(`${method} ${path}: HTTP ${status} ${text.slice(0, 300)}`));
            return;
          }
          this.keepCookies(response.headers["set-cookie"]);
          let parsed;
          try {
            parsed = JSON.parse(text);
          } catch {
            this.stats.error(endpoint, "not-json", text);
            reject(new Failure(`${method} ${path}: the answer is not JSON`));
            return;
          }
          this.stats.record(endpoint, startedAt, endedAt);
          resolve(parsed);
        });
      });
      // A participant's first request opens its connection: how long the TCP handshake took
      // (the server's accept queue) is reported apart from the request's latency, which
      // includes it.
      request.on("socket", (socket) => {
        if (socket.connecting) {
          socket.once("connect", () => this.stats.connected(startedAt, performance.now()));
        }
      });
      request.setTimeout(this.timeoutMs, () => request.destroy(new Error("timed out")));
      request.on("error", (error) => {
        this.stats.error(endpoint, "transport", error.message);
        reject(new Failure(`${method} ${path}: ${error.message}`));
      });
      request.end(payload);
    });
  }
}

// -- what RemoteHRI's client posts ----------------------------------------------------------------

const GRID_KEYS = ["ArrowRight", "ArrowDown", "d", "s"];

function gridWorldAnswer(stimulus, rand, start, end) {
  const human = stimulus.humanAgent ?? { x: 0, y: 0 };
  const goalX = stimulus.goalLocationX ?? 4;
  const goalY = stimulus.goalLocationY ?? 4;
  const keypresses = [];
  let { x, y } = human;
  const moves = Math.abs(goalX - x) + Math.abs(goalY - y) + Math.floor(rand() * 4);
  for (let i = 0; i < moves; i++) {
    const key = GRID_KEYS[Math.floor(rand() * GRID_KEYS.length)];
    keypresses.push({
      keyPress: key,
      timestamp: start + Math.round(((end - start) * (i + 1)) / (moves + 1)),
      state: { humanAgent: { x, y } },
    });
    if (key === "ArrowRight" || key === "d") x = Math.min(x + 1, goalX);
    else y = Math.min(y + 1, goalY);
  }
  return { start, keypresses, end };
}

function continuousEvents(count, rand, start) {
  const events = [];
  let x = 50 + rand() * 50;
  let y = 50 + rand() * 50;
  let angle = 0;
  for (let i = 0; i < count; i++) {
    x += rand() * 3;
    y += rand() * 3;
    angle += (rand() - 0.5) * 0.1;
    events.push({ human: { x, y, angle }, time: start + Math.round(i * 16.7) });
  }
  return events;
}

function robotArmAnswer(rand, start, end) {
  const span = (t0) => ({
    start: { time: t0, x: rand() * 400, y: rand() * 400 },
    end: { time: t0 + 400, x: rand() * 400, y: rand() * 400 },
  });
  return {
    start,
    keypresses: {
      rotation: { q: [span(start + 500)], e: [span(start + 1500)] },
      translation: { ArrowUp: [span(start + 2500)], ArrowLeft: [span(start + 3500)] },
    },
    end,
  };
}

function legacyAnswer(stimulus, rand, now) {
  const start = now - 2000 - Math.floor(rand() * 18000);
  const end = now;
  switch (stimulus.stimulusType) {
    case "grid-world":
      return gridWorldAnswer(stimulus, rand, start, end);
    case "continuous-world":
      return { start, keypresses: continuousEvents(20 + Math.floor(rand() * 40), rand, start), end };
    case "robot-arm":
      return robotArmAnswer(rand, start, end);
    case "survey":
      return {
        start,
        answers: (stimulus.questions ?? []).map((q, i) => ({ id: q.id ?? i, response: "fine" })),
        end,
      };
    default:
      return { start, end };
  }
}

async function legacyParticipant(browser, rand, state, config) {
  await browser.request("name", "GET", "/getExperimentName");
  const ages = ["25", "31", "42", "58"];
  const query = `?&s=female&a=${ages[Math.floor(rand() * ages.length)]}&r=white&h=right`;
  await browser.request("start", "GET", `/startExperiment${query}`);
  state.started = true;
  let reply = await browser.request("stimulus", "POST", "/getNextStimulus", {});
  while (reply.data?.Data !== "Done") {
    const stimulus = reply.data;
    if (stimulus === undefined || !reply.progress) {
      throw new Failure(`/getNextStimulus answered without a stimulus: ${JSON.stringify(reply)}`);
    }
    if (stimulus.stimulusType === "continuous-world" && config.batches > 0) {
      // Full batches while the trial runs, then the final flush when it is won.
      const sizes = Array.from({ length: config.batches - 1 }, () => CONTINUOUS_BATCH);
      for (const size of [...sizes, 20 + Math.floor(rand() * 40)]) {
        if (state.stopping()) return;
        const events = continuousEvents(size, rand, Date.now() - 5000);
        const dumped = await browser.request("batch", "POST", "/getNextStimulus", {
          answer: events,
          dumpQuery: true,
        });
        if (dumped.progress !== false) throw new Failure("a dumpQuery batch answered progress");
        state.batches += 1;
      }
    }
    if (state.stopping()) return;
    const answer = legacyAnswer(stimulus, rand, Date.now());
    const body = {
      ...answer,
      clockTime: new Date().toISOString(),
      latency: (answer.end - answer.start) / 1000,
      answer,
    };
    reply = await browser.request("answer", "POST", "/getNextStimulus", body);
    state.answered += 1;
  }
  state.finished = true;
  if (state.stopping()) return;
  await browser.request("end", "GET", "/endExperiment");
  state.ended = true;
}

async function nativeParticipant(browser, rand, state, config, index) {
  const pid = `bench${config.seed}x${index}`;
  const started = await browser.request("start", "POST", `/api/experiments/${config.slug}/sessions`, {
    url_params: { PROLIFIC_PID: pid, STUDY_ID: "bench", SESSION_ID: `s${index}` },
    resume: null,
    start_key: `bench-${config.seed}-${index}-${Math.floor(rand() * 1e9)}`.padEnd(16, "0"),
  });
  state.started = true;
  state.session_id = started.session_id;
  browser.headers.Authorization = `Bearer ${started.token}`;
  const path = `/api/sessions/${started.session_id}`;
  let session = await browser.request("state", "GET", path);
  while (session.status === "active") {
    const trial = session.trial;
    if (!trial) throw new Failure(`an active session without a trial: ${JSON.stringify(session)}`);
    if (!(trial.trial_id in config.answers)) {
      throw new Failure(`no answer for trial ${trial.trial_id} (${trial.trial_type})`);
    }
    if (state.stopping()) return;
    const after = await browser.request("result", "POST", `${path}/results`, {
      trial_index: trial.trial_index,
      trial_id: trial.trial_id,
      response: config.answers[trial.trial_id],
      rt_ms: Math.round(300 + rand() * 4700),
      client: { bench: true },
    });
    state.answered += 1;
    // The answer's reply is the session's new state: the last one completes it.
    state.finished = after.status === "completed";
    if (state.stopping()) return;
    session = await browser.request("state", "GET", path);
  }
  state.ended = session.status === "completed";
}

function percentile(sorted, q) {
  if (!sorted.length) return null;
  const rank = Math.min(sorted.length - 1, Math.max(0, Math.ceil((q / 100) * sorted.length) - 1));
  return Math.round(sorted[rank] * 100) / 100;
}

function summary(latencies) {
  const sorted = Float64Array.from(latencies).sort();
  const mean = sorted.length ? sorted.reduce((a, b) => a + b, 0) / sorted.length : null;
  return {
    count: sorted.length,
    p50: percentile(sorted, 50),
    p90: percentile(sorted, 90),
    p99: percentile(sorted, 99),
    max: sorted.length ? Math.round(sorted[sorted.length - 1] * 100) / 100 : null,
    mean: mean === null ? null : Math.round(mean * 100) / 100,
  };
}

async function main() {
  const config = readConfig();
  const stats = new Stats();
  const participants = [];
  const began = performance.now();
  const timed = config.seconds !== undefined;
  let stopAt = Infinity;
  if (timed) {
    stats.windowStart = began + config.warmup_s * 1000;
    stats.windowEnd = stats.windowStart + config.seconds * 1000;
    stopAt = stats.windowEnd;
  } else {
    stats.windowStart = began;
  }
  const stopping = () => performance.now() >= stopAt;
  let cpuAtWindow = null;
  let cpuAtEnd = null;
  const windowTimers = [];
  if (timed) {
    windowTimers.push(setTimeout(() => (cpuAtWindow = process.cpuUsage()), config.warmup_s * 1000));
    windowTimers.push(setTimeout(() => (cpuAtEnd = process.cpuUsage()), (config.warmup_s + config.seconds) * 1000));
  } else {
    cpuAtWindow = process.cpuUsage();
  }
  let next = 0;
  const run = config.flow === "legacy" ? legacyParticipant : nativeParticipant;

  async function user() {
    while (!stopping() && (timed || next < config.participants)) {
      const index = next++;
      const state = {
        index,
        started: false,
        finished: false,
        ended: false,
        failed: false,
        answered: 0,
        batches: 0,
        session_id: null,
        stopping,
      };
      participants.push(state);
      const browser = new Browser(config, stats, index);
      try {
        await run(browser, random(config.seed * 1_000_003 + index), state, config, index);
      } catch (error) {
        state.failed = true;
        if (!(error instanceof Failure)) stats.error("participant", "exception", String(error));
      } finally {
        browser.close();
      }
    }
  }

  await Promise.all(Array.from({ length: config.concurrency }, user));
  const endedAt = performance.now();
  for (const timer of windowTimers) clearTimeout(timer);
  cpuAtEnd ??= process.cpuUsage();
  cpuAtWindow ??= process.cpuUsage();
  const windowS = timed ? config.seconds : (endedAt - began) / 1000;
  const cpu = process.cpuUsage(cpuAtWindow);
  const cpuInWindow = {
    user: cpuAtEnd.user - cpuAtWindow.user,
    system: cpuAtEnd.system - cpuAtWindow.system,
  };
  const all = [];
  const endpoints = {};
  for (const [name, latencies] of stats.samples) {
    endpoints[name] = summary(latencies);
    all.push(...latencies);
  }
  const count = (key) => participants.filter((p) => p[key]).length;
  const report = {
    flow: config.flow,
    concurrency: config.concurrency,
    window_s: windowS,
    wall_s: (endedAt - began) / 1000,
    requests: all.length,
    requests_total: stats.total,
    requests_per_s: all.length / windowS,
    overall: summary(all),
    endpoints,
    connect: summary(stats.connects),
    errors: Object.fromEntries(stats.errors),
    failures: stats.failures,
    participants: {
      run: participants.length,
      started: count("started"),
      finished: count("finished"),
      ended: count("ended"),
      failed: count("failed"),
      answers: participants.reduce((n, p) => n + p.answered, 0),
      batches: participants.reduce((n, p) => n + p.batches, 0),
    },
    sessions: participants
      .filter((p) => p.session_id !== null)
      .map((p) => ({ id: p.session_id, finished: p.finished, answered: p.answered })),
    generator_cpu: {
      user_s: cpuInWindow.user / 1e6,
      system_s: cpuInWindow.system / 1e6,
      percent_of_core: (100 * (cpuInWindow.user + cpuInWindow.system)) / 1e6 / windowS,
      total_s: (cpu.user + cpu.system) / 1e6,
    },
  };
  process.stdout.write(`${JSON.stringify(report)}\n`);
}

main().catch((error) => {
  process.stderr.write(`participants.mjs: ${error.message}\n`);
  process.exit(2);
});
