// The import layers of the participant client (client/src), checked by `npm run lint` (make test's
// checks lane) with dependency-cruiser. A module may import its own folder and the folders below it:
//
//   main.tsx -> App.tsx -> session/            the top: the study's flow, its pages, the trial host
//                          stimuli/            one folder per stimulus type (stimuli/registry.ts)
//                          live/               the live-trial loop, its socket, renderers' host
//                          components/ input/  shared components; devices (gamepad, keys, spec)
//                          questions/          question fields and answers
//                          lib/                urls, sanitising, storage, router, media helpers
//                          api/                the server's types and client: the bottom
//
// Tests (*.test.ts, *.test.tsx) and test/ (their fakes and fixtures) may import anything; nothing
// else may import them. No import cycles, type-only imports included (live/: see no-circular-live).
//
// Exceptions that hold today, each one module named below (moving them needs a change in live/):
// - stimuli/types.ts, the props every stimulus gets (types only, from api/), is imported by
//   components/MediaStimulus.tsx and live/LiveTrial.tsx: a contract, not a stimulus.
// - live/LiveTrial.tsx shows stimuli/active/ActivePlaceholder.tsx. TODO(issue 14): move it to components/.
// - input/deviceHelp.ts names keys with live/keyHelp.ts's keyName. TODO(issue 14): move keyName to input/.

const SRC = "^client/src/";
const TEST = "(\\.test\\.tsx?$|^client/src/test/)";
const STIMULUS_PROPS = "stimuli/types\\.ts$";

/** A rule: modules of `folder` import only from `allowed` (folders of client/src, or exact module paths). */
function layer(name, folder, allowed, comment) {
  return {
    name,
    comment,
    severity: "error",
    from: { path: `${SRC}${folder}`, pathNot: TEST },
    to: { path: SRC, pathNot: [`${SRC}(${allowed.join("|")})`] },
  };
}

/** @type {import('dependency-cruiser').IConfiguration} */
module.exports = {
  forbidden: [
    {
      name: "no-circular",
      comment: "An import cycle: break it by moving the shared part one layer down.",
      severity: "error",
      from: { path: SRC, pathNot: "^client/src/live/" },
      to: { circular: true },
    },
    {
      // TODO(issue 14): live/renderer.ts takes a type from live/assistance.ts, which takes isRecord from
      // live/renderer.ts; once isRecord lives elsewhere (lib/), drop this rule and the pathNot above.
      name: "no-circular-live",
      comment: "An import cycle in live/ (one through a type-only import is tolerated there for now).",
      severity: "error",
      from: { path: "^client/src/live/" },
      to: { circular: true, viaOnly: { dependencyTypesNot: ["type-only"] } },
    },
    {
      name: "no-test-imports",
      comment: "Only tests import the tests' fakes, fixtures and other tests.",
      severity: "error",
      from: { path: SRC, pathNot: TEST },
      to: { path: TEST },
    },
    layer("api-is-the-bottom", "api/", ["api/"], "api/ imports no other folder of the client."),
    layer("lib-above-api", "lib/", ["api/", "lib/"], "lib/ imports only api/."),
    layer("questions-above-lib", "questions/", ["api/", "lib/", "questions/"], "questions/ imports only lib/ and api/."),
    layer(
      "components-above-questions",
      "components/",
      ["api/", "lib/", "questions/", "components/", STIMULUS_PROPS],
      "components/ imports questions/, lib/, api/ (and the stimulus props' type).",
    ),
    layer(
      "input-above-lib",
      "input/",
      ["api/", "lib/", "input/", "live/keyHelp\\.ts$"],
      "input/ imports lib/ and api/ (and, for now, live/keyHelp.ts's keyName).",
    ),
    layer(
      "live-below-stimuli",
      "live/",
      ["api/", "lib/", "questions/", "components/", "input/", "live/", STIMULUS_PROPS, "stimuli/active/ActivePlaceholder\\.tsx$"],
      "live/ imports components/, input/ and below; of stimuli/ only the props' type and (for now) the active placeholder.",
    ),
    layer(
      "stimuli-below-session",
      "stimuli/",
      ["api/", "lib/", "questions/", "components/", "input/", "live/", "stimuli/"],
      "stimuli/ imports live/, components/, input/ and below; never session/ or App.",
    ),
    layer(
      "session-below-app",
      "session/",
      ["api/", "lib/", "questions/", "components/", "input/", "live/", "stimuli/", "session/"],
      "session/ imports everything but App.tsx and main.tsx.",
    ),
  ],
  options: {
    doNotFollow: { path: "node_modules" },
    includeOnly: SRC,
    exclude: { path: "\\.css$" },
    tsPreCompilationDeps: true,
    enhancedResolveOptions: { extensions: [".ts", ".tsx", ".js", ".json"] },
  },
};
