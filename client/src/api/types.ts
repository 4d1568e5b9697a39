/**
 * Types of the participant API (docs/participant-api.md).
 *
 * Every server type comes from the generated `schema.ts` (`npm run gen:api` after the
 * server's `client/openapi.json` changed); nothing here restates a server type. A trial's
 * `spec` is the union of the server's spec models, discriminated by `stimulusType`.
 */
import type { components } from "./schema";

type Schemas = components["schemas"];

export type JsonValue = string | number | boolean | null | JsonValue[] | { [key: string]: JsonValue };

// --- generated from the server's OpenAPI document ---

export type ErrorItem = Schemas["ProblemItem"];
/** The error body's `detail`, with `errors` always present once normalised. */
export type ErrorDetail = Required<Schemas["ErrorBody"]>;
export type ExperimentSummary = Schemas["ExperimentSummary"];
export type ExperimentDetail = Schemas["ExperimentDetail"];
export type Credentials = Schemas["SessionCredentials"];
export type StartSessionRequest = Schemas["StartRequest"];
export type StartSessionResponse = Schemas["StartResponse"];
export type Completion = Schemas["Completion"];
export type SessionExperiment = Schemas["ExperimentRef"];
export type SessionStatus = Schemas["SessionState"]["status"];

type GeneratedTrial = Schemas["TrialView"];
type GeneratedState = Schemas["SessionState"];
type GeneratedResult = Schemas["ResultSubmission"];

// --- a spec as it is served ---

/** `K` unless it is an index signature's key (`string`, `number`). */
export type Declared<K> = string extends K ? never : number extends K ? never : K;
type NullableKeys<T> = keyof { [K in keyof T as Declared<K> extends never ? never : null extends T[K] ? K : never]: 0 };

/**
 * A spec object as the server sends it: the server drops every `null` value of a spec
 * (`model_dump(exclude_none=True)`, nested objects too), so a key whose type allows `null`
 * is optional and never `null`. The generated types list those keys as required `T | null`
 * (openapi-typescript's `defaultNonNullable` turns every key with a `default`, even
 * `default: null`, into a required key). Keys of the experiment file the server does not
 * know stay in the index signature (`unknown`). Once the OpenAPI document marks those keys
 * optional and non-null, this is the identity.
 */
export type Served<T> = T extends readonly (infer E)[]
  ? Served<E>[]
  : T extends object
    ? { [K in keyof T as K extends NullableKeys<T> ? K : never]?: Served<Exclude<T[K], null>> } & {
        [K in keyof T as K extends NullableKeys<T> ? never : K]: Served<T[K]>;
      }
    : T;

/** A trial's `spec`: one of the server's spec models (`TextDisplaySpec` … `RobotArmSpec`). */
export type TrialSpec = Served<GeneratedTrial["spec"]>;
export type StimulusType = TrialSpec["stimulusType"];
/** The spec of one `stimulusType`. */
export type SpecOf<K extends StimulusType> = Extract<TrialSpec, { stimulusType: K }>;

export type TextDisplaySpec = Served<Schemas["TextDisplaySpec"]>;
export type ConsentSpec = Served<Schemas["ConsentSpec"]>;
export type ImageSpec = Served<Schemas["ImageSpec"]>;
export type AudioSpec = Served<Schemas["AudioSpec"]>;
export type VideoSpec = Served<Schemas["VideoSpec"]>;
export type SurveySpec = Served<Schemas["SurveySpec"]>;
export type PostExperimentQuestionnaireSpec = Served<Schemas["PostExperimentQuestionnaireSpec"]>;
export type GridWorldSpec = Served<Schemas["GridWorldSpec"]>;
export type GridWorldModesSpec = Served<Schemas["GridWorldModesSpec"]>;
export type GridWorldSE2ModesSpec = Served<Schemas["GridWorldSE2ModesSpec"]>;
export type ContinuousWorldSpec = Served<Schemas["ContinuousWorldSpec"]>;
export type ContinuousWorldDynamicSpec = Served<Schemas["ContinuousWorldDynamicSpec"]>;
export type RobotArmSpec = Served<Schemas["RobotArmSpec"]>;

export type GridCell = Served<Schemas["GridCell"]>;
export type GridObstacle = Served<Schemas["GridObstacle"]>;
export type ContinuousAgent = Served<Schemas["ContinuousAgent"]>;
export type RectObstacle = Served<Schemas["RectObstacle"]>;
export type ArmLink = Served<Schemas["ArmLink"]>;
export type ArmGoal = Served<Schemas["ArmGoal"]>;

/** A question as it arrives (normalised by the server: `id`, `type`, `text`, `required` always set). */
export type Question = Served<Schemas["Question"]>;
export type QuestionType = Question["type"];
/** A row of a `likert-matrix` question. */
export type MatrixItem = Served<Schemas["MatrixItem"]>;

/** The specs whose response is `{"answers": …}` from their `questions`. */
export type QuestionsSpec = SpecOf<"image" | "audio" | "video" | "survey" | "post-experiment-questionnaire">;

export type Trial = Omit<GeneratedTrial, "spec"> & { spec: TrialSpec };

export type SessionState = Omit<GeneratedState, "trial"> & { trial: Trial | null };

/** What the client sends as `client` (free-form for the server). */
export interface ClientInfo {
  [key: string]: unknown;
  user_agent: string;
  viewport: [number, number];
}

export type ResultRequest = Omit<GeneratedResult, "response" | "rt_ms" | "client"> & {
  response: JsonValue;
  rt_ms: number | null;
  client: ClientInfo;
};

// What each live world sends, per stimulus type (stimuli/types/<type>/wire.py): the scene of
// `welcome.scene` and the snapshot of `welcome.snapshot` / `snapshot.snapshot`. The messages
// carry them as plain JSON objects; the renderers read them with runtime checks into their
// own types, whose fields are typed against these where they are the same.
export type GridWorldScene = Schemas["GridWorldScene"];
export type GridWorldSnapshot = Schemas["GridWorldSnapshot"];
export type GridWorldModesScene = Schemas["GridWorldModesScene"];
export type GridWorldModesSnapshot = Schemas["GridWorldModesSnapshot"];
export type GridWorldSE2ModesScene = Schemas["GridWorldSE2ModesScene"];
export type GridWorldSE2ModesSnapshot = Schemas["GridWorldSE2ModesSnapshot"];
export type ContinuousWorldScene = Schemas["ContinuousWorldScene"];
export type ContinuousWorldDynamicScene = Schemas["ContinuousWorldDynamicScene"];
export type ContinuousWorldSnapshot = Schemas["ContinuousWorldSnapshot"];
export type RobotArmScene = Schemas["RobotArmScene"];
export type RobotArmSnapshot = Schemas["RobotArmSnapshot"];
export type RobotArm6DofScene = Schemas["RobotArm6DofScene"];
export type RobotArm6DofSnapshot = Schemas["RobotArm6DofSnapshot"];
export type PointRobotModesScene = Schemas["PointRobotModesScene"];
export type PointRobotModesSnapshot = Schemas["PointRobotModesSnapshot"];
