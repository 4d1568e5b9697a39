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
// else may import them. No import cycles, type-only imports included.
//
// One exception, a module named below: stimuli/types.ts, the props every stimulus gets (types
// only, from api/), is imported by components/ and live/LiveTrial.tsx: a contract, not a stimulus.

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
      from: { path: SRC },
      to: { circular: true },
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
    layer("input-above-lib", "input/", ["api/", "lib/", "input/"], "input/ imports lib/ and api/."),
    layer(
      "live-below-stimuli",
      "live/",
      ["api/", "lib/", "questions/", "components/", "input/", "live/", STIMULUS_PROPS],
      "live/ imports components/, input/ and below; of stimuli/ only the props' type.",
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
