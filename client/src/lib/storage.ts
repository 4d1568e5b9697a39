import type { Credentials, ResultRequest } from "../api/types";

/** What is kept of a result until the server has answered it. */
export interface PendingResult {
  session_id: string;
  body: ResultRequest;
}

export const credentialsKey = (slug: string): string => `remotehri:${slug}`;
export const pendingKey = (slug: string): string => `remotehri:${slug}:pending`;
export const startKeyKey = (slug: string): string => `remotehri:${slug}:start`;

function storage(): Storage | null {
  try {
    return typeof localStorage === "undefined" ? null : localStorage;
  } catch {
    return null; // access denied (privacy settings)
  }
}

function readJson(key: string): unknown {
  try {
    const raw = storage()?.getItem(key);
    return raw ? (JSON.parse(raw) as unknown) : null;
  } catch {
    return null;
  }
}

function writeJson(key: string, value: unknown): void {
  try {
    storage()?.setItem(key, JSON.stringify(value));
  } catch {
    // Storage full or denied: the study still runs, only resuming after a reload is lost.
  }
}

function remove(key: string): void {
  try {
    storage()?.removeItem(key);
  } catch {
    // ignore
  }
}

function isRecord(value: unknown): value is Record<string, unknown> {
  return typeof value === "object" && value !== null && !Array.isArray(value);
}

export function parseCredentials(value: unknown): Credentials | null {
  if (!isRecord(value)) return null;
  const { session_id, token } = value;
  return typeof session_id === "string" && session_id && typeof token === "string" && token ? { session_id, token } : null;
}

export function parsePending(value: unknown): PendingResult | null {
  if (!isRecord(value) || typeof value["session_id"] !== "string") return null;
  const body = value["body"];
  if (!isRecord(body) || typeof body["trial_index"] !== "number" || typeof body["trial_id"] !== "string") {
    return null;
  }
  return { session_id: value["session_id"], body: body as unknown as ResultRequest };
}

export const loadCredentials = (slug: string): Credentials | null => parseCredentials(readJson(credentialsKey(slug)));
export const saveCredentials = (slug: string, creds: Credentials): void =>
  writeJson(credentialsKey(slug), { session_id: creds.session_id, token: creds.token });
export const clearCredentials = (slug: string): void => remove(credentialsKey(slug));

export const loadPending = (slug: string): PendingResult | null => parsePending(readJson(pendingKey(slug)));
export const savePending = (slug: string, pending: PendingResult): void => writeJson(pendingKey(slug), pending);
export const clearPending = (slug: string): void => remove(pendingKey(slug));

/** The key of a start not yet answered: a reload re-sends it, so a start whose answer was lost
 * gets the session it made (the server refuses a participant id started elsewhere). */
export function loadStartKey(slug: string): string {
  const stored = readJson(startKeyKey(slug));
  if (typeof stored === "string" && /^[A-Za-z0-9_-]{16,128}$/.test(stored)) return stored;
  const bytes = new Uint8Array(24);
  crypto.getRandomValues(bytes);
  const key = btoa(String.fromCharCode(...bytes))
    .replaceAll("+", "-")
    .replaceAll("/", "_");
  writeJson(startKeyKey(slug), key);
  return key;
}
export const clearStartKey = (slug: string): void => remove(startKeyKey(slug));
