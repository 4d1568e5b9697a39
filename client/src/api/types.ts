/**
 * Types of the participant API (docs/participant-api.md).
 *
 * Written by hand from the contract until the server's OpenAPI document
 * (client/openapi.json) exists; then derived from the generated schema.ts.
 */

export type JsonValue =
  | string
  | number
  | boolean
  | null
  | JsonValue[]
  | { [key: string]: JsonValue };

export interface ErrorItem {
  path: string;
  message: string;
}

export interface ErrorDetail {
  code: string;
  message: string;
  errors: ErrorItem[];
}

export interface ExperimentSummary {
  slug: string;
  name: string;
  version: string;
}

export interface Credentials {
  session_id: string;
  token: string;
}

export interface StartSessionRequest {
  url_params: Record<string, string>;
  resume: Credentials | null;
}

export interface StartSessionResponse extends Credentials {
  resumed: boolean;
}

export type SessionStatus = "active" | "completed" | "declined" | "abandoned";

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

export interface Question {
  id: string;
  type: QuestionType | string;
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

/** The `spec` of a trial: common keys, the stimulus' own keys, and anything else of the file. */
export interface TrialSpec {
  stimulusType: string;
  title?: string | null;
  instructions?: string | null;
  postText?: string | null;
  continueWith?: "button" | "anyKey" | null;
  continueLabel?: string | null;
  [key: string]: unknown;
}

export interface Trial {
  trial_index: number;
  trial_id: string;
  trial_type: string;
  block_name: string | null;
  active: boolean;
  spec: TrialSpec;
}

export interface Completion {
  code: string | null;
  redirect_url: string | null;
  message: string;
}

export interface SessionExperiment {
  slug: string;
  name: string;
  files_base: string;
}

export interface SessionState {
  session_id: string;
  status: SessionStatus;
  experiment: SessionExperiment;
  trial_index: number;
  trial_count: number;
  trial: Trial | null;
  completion: Completion | null;
}

export interface ClientInfo {
  user_agent: string;
  viewport: [number, number];
}

export interface ResultRequest {
  trial_index: number;
  trial_id: string;
  response: JsonValue;
  rt_ms: number | null;
  client: ClientInfo;
}
