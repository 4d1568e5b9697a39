/**
 * Types of the participant API (docs/participant-api.md).
 *
 * Everything the server describes in its OpenAPI document comes from the generated
 * `schema.ts` (`npm run gen:api` after the server's `client/openapi.json` changed).
 * The server leaves a trial's `spec` free-form (`{[key: string]: unknown}`); the
 * contract's keys of a spec and of its questions are described here as what the client
 * reads from that object.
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

// --- the contract's keys of the free-form `spec` ---

export type QuestionType =
  | "text"
  | "textarea"
  | "number"
  | "slider"
  | "dropdown"
  | "single"
  | "multiple"
  | "likert"
  | "likert-matrix";

export interface QuestionItem {
  id: string;
  text: string;
}

/** A question as it arrives (normalised by the server). */
export interface Question {
  id: string;
  type: QuestionType | (string & {});
  text: string;
  required: boolean;
  options?: string[] | null;
  min?: number | null;
  max?: number | null;
  step?: number | null;
  initial?: number | null;
  minDescription?: string | null;
  maxDescription?: string | null;
  points?: number | null;
  anchors?: string[] | null;
  items?: QuestionItem[] | null;
  placeholder?: string | null;
}

/** A trial's `spec`: the common keys, and the stimulus' own keys (read with lib/spec.ts). */
export type TrialSpec = GeneratedTrial["spec"] & {
  stimulusType: string;
  title?: string | null;
  instructions?: string | null;
  postText?: string | null;
  continueWith?: "button" | "anyKey" | null;
  continueLabel?: string | null;
};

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
