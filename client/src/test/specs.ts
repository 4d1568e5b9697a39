import type { Declared, Question, SpecOf, StimulusType } from "../api/types";

/**
 * Test fixtures of trial specs and questions, built as the server serves them: the keys the
 * test gives, every key with a non-null server default filled in, and no `null` keys (the
 * server leaves them out). `specs.test.ts` checks these defaults against `openapi.json`.
 */

/** `S` with only its declared keys (no index signature), so typos in the table are errors. */
type DeclaredOnly<S> = { [K in keyof S as Declared<K>]: S[K] };
/** `S` without the keys `D`; unlike `Omit`, it keeps the declared keys of a type with an index signature. */
type Without<S, D> = { [K in keyof S as K extends D ? never : K]: S[K] };

const PASSIVE = { continueWith: "button", continueLabel: "Continue" } as const;
const ACTIVE = { continueWith: "anyKey", continueLabel: "Continue" } as const;
const QUESTIONS = { ...PASSIVE, questions: [] };
const GRID = { ...ACTIVE, obstacles: [], visualizeGridLines: true };
const CONTINUOUS = { ...ACTIVE, fps: 60, gridApproximation: 3, obstacles: [], goalWidth: 100, goalHeight: 100 };

/** The server's defaults of each spec (`questions`, `obstacles`: its `default_factory=list`). */
export const SPEC_DEFAULTS = {
  "text-display": { ...PASSIVE, text: "" },
  consent: {
    ...PASSIVE,
    agreeLabel: "I agree",
    declineLabel: "I do not agree",
    declineMessage: "You declined to take part. Thank you for your time; you may close this page.",
  },
  image: { ...QUESTIONS, alt: "" },
  audio: { ...QUESTIONS, mustComplete: true, autoplay: false },
  video: { ...QUESTIONS, mustComplete: true, autoplay: false, captionsLanguage: "en", captionsLabel: "Captions" },
  survey: { ...QUESTIONS, submitLabel: "Submit" },
  // The server fills RemoteHRI's default questionnaire when `questions` is empty: give them.
  "post-experiment-questionnaire": { ...QUESTIONS, submitLabel: "Submit" },
  // `cues` (all four), `prompts`, `choices`, `labels` and `keys` have default factories the server
  // always fills: a test gives them.
  "assistance-tuning": {
    ...PASSIVE,
    text: "<p>Did the robot help you too much or too little? Ask for a change.</p>",
    minCues: 0,
    maxCues: 10,
    speech: true,
  },
  // `modeSwitching`, `trainingPrompts` and `truth` are filled in from the device: a test gives them.
  "interface-calibration": { ...PASSIVE, device: "sip-and-puff", blocks: 6, timeLimit: 5, refresher: true },
  // `input` has no default: a test gives it.
  "device-check": { ...PASSIVE, adjustable: true, requireDevice: true },
  "grid-world": GRID,
  "grid-world-modes": { ...GRID, numModes: 2, currentMode: 1 },
  "grid-world-se2-modes": { ...GRID, numModes: 3, currentMode: 1, goalAngle: 0 },
  "continuous-world": CONTINUOUS,
  "continuous-world-dynamic": CONTINUOUS,
  "robot-arm": {
    ...ACTIVE,
    jointAngularVelocity: 0.03,
    handVelocity: 5,
    winPositionThreshold: 0.95,
    wallWidth: 50,
    linkHeight: 100,
    linkWidth: 25,
    linkRadius: 10,
    constraintsVisible: false,
    robotA: 75,
    handColor: "pink",
  },
  "robot-arm-6dof": {
    ...ACTIVE,
    interface: "joystick-3axis-3d",
    maxLinearSpeed: 0.2,
    maxAngularSpeed: 0.6,
    maxJointSpeed: 1,
    positionThreshold: 0.03,
    orientationThreshold: 0.25,
    restrictToMode: true,
    startJitter: 0,
  },
  "point-robot-modes": {
    ...ACTIVE,
    workspaceWidth: 1,
    workspaceHeight: 1,
    positionThreshold: 0.05,
    angleThreshold: Math.PI / 8,
    modeSwitching: "bidirectional-cyclic",
    maxLinearSpeed: 0.2,
    maxAngularSpeed: Math.PI / 4,
    turnLocations: [],
  },
} satisfies { [K in StimulusType]: Partial<DeclaredOnly<SpecOf<K>>> };

type Defaulted<K extends StimulusType> = keyof (typeof SPEC_DEFAULTS)[K] & keyof SpecOf<K>;

/** What a test gives for a `K` spec: every key without a server default, and any other key it sets. */
export type SpecKeys<K extends StimulusType> = Without<SpecOf<K>, Defaulted<K> | "stimulusType"> & Partial<Pick<SpecOf<K>, Defaulted<K>>>;

/** A fresh copy of a type's defaults (no array shared between fixtures). */
function defaults<K extends StimulusType>(type: K): (typeof SPEC_DEFAULTS)[K] {
  return structuredClone(SPEC_DEFAULTS[type]);
}

const BUILDERS: { [K in StimulusType]: (keys: SpecKeys<K>) => SpecOf<K> } = {
  "text-display": (keys) => ({ ...defaults("text-display"), ...keys, stimulusType: "text-display" }),
  consent: (keys) => ({ ...defaults("consent"), ...keys, stimulusType: "consent" }),
  image: (keys) => ({ ...defaults("image"), ...keys, stimulusType: "image" }),
  audio: (keys) => ({ ...defaults("audio"), ...keys, stimulusType: "audio" }),
  video: (keys) => ({ ...defaults("video"), ...keys, stimulusType: "video" }),
  survey: (keys) => ({ ...defaults("survey"), ...keys, stimulusType: "survey" }),
  "post-experiment-questionnaire": (keys) => ({
    ...defaults("post-experiment-questionnaire"),
    ...keys,
    stimulusType: "post-experiment-questionnaire",
  }),
  "assistance-tuning": (keys) => ({ ...defaults("assistance-tuning"), ...keys, stimulusType: "assistance-tuning" }),
  "interface-calibration": (keys) => ({ ...defaults("interface-calibration"), ...keys, stimulusType: "interface-calibration" }),
  "device-check": (keys) => ({ ...defaults("device-check"), ...keys, stimulusType: "device-check" }),
  "grid-world": (keys) => ({ ...defaults("grid-world"), ...keys, stimulusType: "grid-world" }),
  "grid-world-modes": (keys) => ({ ...defaults("grid-world-modes"), ...keys, stimulusType: "grid-world-modes" }),
  "grid-world-se2-modes": (keys) => ({ ...defaults("grid-world-se2-modes"), ...keys, stimulusType: "grid-world-se2-modes" }),
  "continuous-world": (keys) => ({ ...defaults("continuous-world"), ...keys, stimulusType: "continuous-world" }),
  "continuous-world-dynamic": (keys) => ({ ...defaults("continuous-world-dynamic"), ...keys, stimulusType: "continuous-world-dynamic" }),
  "robot-arm": (keys) => ({ ...defaults("robot-arm"), ...keys, stimulusType: "robot-arm" }),
  "robot-arm-6dof": (keys) => ({ ...defaults("robot-arm-6dof"), ...keys, stimulusType: "robot-arm-6dof" }),
  "point-robot-modes": (keys) => ({ ...defaults("point-robot-modes"), ...keys, stimulusType: "point-robot-modes" }),
};

/** A `type` spec as the server serves it, e.g. `makeSpec("survey", { questions })`. */
export function makeSpec<K extends StimulusType>(type: K, keys: SpecKeys<K>): SpecOf<K> {
  return BUILDERS[type](keys);
}

/** The server's defaults of a question. */
export const QUESTION_DEFAULTS = { text: "", required: true } satisfies Partial<DeclaredOnly<Question>>;

/** A question as the server serves it (its `id` and `type` given; no `null` keys). */
export function makeQuestion(keys: Pick<Question, "id" | "type"> & Partial<Question>): Question {
  return { ...QUESTION_DEFAULTS, ...keys };
}
