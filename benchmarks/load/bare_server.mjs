// A bare Node http server speaking RemoteHRI's participant routes from memory: the ceiling of
// what the load generator can drive on this machine (participants.mjs's own-bottleneck check).
//
//   PORT=3200 node benchmarks/load/bare_server.mjs Experiment.json
//
// It serves the file's trials in file order (blocks' preTrials, trials, postTrials), keeps each
// participant's position in a Map under a cookie, answers every /getNextStimulus as RemoteHRI's
// server does (the current stimulus for {} and dumpQuery batches, the next one for an answer,
// {"Data": "Done"} at the end) and stores nothing.

import http from "node:http";
import { readFileSync } from "node:fs";

const path = process.argv[2];
if (!path) {
  process.stderr.write("usage: bare_server.mjs EXPERIMENT.json\n");
  process.exit(2);
}
const experiment = JSON.parse(readFileSync(path, "utf8"));
const stimuli = [...(experiment.preExperiment ?? [])];
for (const block of experiment.blocks ?? []) {
  for (const key of ["preTrials", "trials", "postTrials"]) {
    for (const trial of block[key] ?? []) stimuli.push({ ...trial, blockName: block.blockName });
  }
}
stimuli.forEach((stimulus, i) => (stimulus.trialIndex = i));
const positions = new Map();
let participants = 0;

function send(response, body, headers = {}) {
  const text = JSON.stringify(body);
  response.writeHead(200, {
    "Content-Type": "application/json",
    "Content-Length": Buffer.byteLength(text),
    ...headers,
  });
  response.end(text);
}

function participant(request) {
  const match = /(?:^|;\s*)bare=(\d+)/.exec(request.headers.cookie ?? "");
  return match ? Number(match[1]) : null;
}

function reply(position) {
  return position >= stimuli.length ? { Data: "Done" } : stimuli[position];
}

const server = http.createServer((request, response) => {
  const url = request.url ?? "/";
  const chunks = [];
  request.on("data", (chunk) => chunks.push(chunk));
  request.on("end", () => {
    if (url.startsWith("/getExperimentName")) return send(response, { name: "bare" });
    if (url.startsWith("/startExperiment")) {
      participants += 1;
      positions.set(participants, 0);
      return send(
        response,
        { Data: "Experiment session initialized", Experiment: "bare", Time: new Date().toISOString() },
        { "Set-Cookie": `bare=${participants}; Path=/; HttpOnly` },
      );
    }
    const id = participant(request);
    if (url.startsWith("/endExperiment")) {
      positions.delete(id);
      return send(response, { Data: "Experiment session terminated", Experiment: "bare" });
    }
    if (url.startsWith("/getNextStimulus") && positions.has(id)) {
      const body = JSON.parse(Buffer.concat(chunks).toString("utf8") || "{}");
      let position = positions.get(id);
      const answered = !body.dumpQuery && body.answer;
      if (answered) positions.set(id, ++position);
      return send(response, { data: reply(position), progress: !body.dumpQuery || !body.answer });
    }
    response.writeHead(404).end();
  });
});
server.keepAliveTimeout = 5000;
server.listen(Number(process.env.PORT) || 3200, "127.0.0.1");
