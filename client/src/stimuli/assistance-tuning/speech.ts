import { useCallback, useEffect, useMemo, useRef, useState } from "react";

/*
 * The Web Speech API's recognition, as far as it is used here. TypeScript's DOM library does
 * not declare it (only Chromium and Safari have it, Chromium as `webkitSpeechRecognition`).
 */
interface RecognitionAlternative {
  readonly transcript: string;
}
interface RecognitionResult {
  readonly isFinal: boolean;
  readonly length: number;
  readonly [index: number]: RecognitionAlternative | undefined;
}
interface RecognitionEvent {
  readonly resultIndex: number;
  readonly results: { readonly length: number; readonly [index: number]: RecognitionResult | undefined };
}
interface RecognitionErrorEvent {
  readonly error: string;
}
export interface Recognition {
  continuous: boolean;
  interimResults: boolean;
  lang: string;
  maxAlternatives: number;
  onresult: ((event: RecognitionEvent) => void) | null;
  onerror: ((event: RecognitionErrorEvent) => void) | null;
  onend: (() => void) | null;
  start(): void;
  abort(): void;
}
export type RecognitionConstructor = new () => Recognition;

/** The browser's speech recognition, or null where it has none (headless chromium, Firefox). */
export function findSpeechRecognition(scope: object = globalThis): RecognitionConstructor | null {
  const host = scope as { SpeechRecognition?: unknown; webkitSpeechRecognition?: unknown };
  const found = host.SpeechRecognition ?? host.webkitSpeechRecognition;
  return typeof found === "function" ? (found as RecognitionConstructor) : null;
}

/** Errors after which listening cannot go on (no microphone, no permission, no service). */
const FATAL_ERRORS = new Set(["not-allowed", "service-not-allowed", "audio-capture", "network", "language-not-supported"]);

/** The finished phrases of a result event, each as its list of alternatives. */
function finalPhrases(event: RecognitionEvent): string[][] {
  const phrases: string[][] = [];
  for (let i = event.resultIndex; i < event.results.length; i += 1) {
    const result = event.results[i];
    if (!result?.isFinal) continue;
    const alternatives: string[] = [];
    for (let j = 0; j < result.length; j += 1) {
      const alternative = result[j];
      if (alternative) alternatives.push(alternative.transcript);
    }
    phrases.push(alternatives);
  }
  return phrases;
}

export interface SpeechInput {
  /** The browser can listen at all. */
  supported: boolean;
  listening: boolean;
  setListening: (on: boolean) => void;
  /** Why listening stopped by itself (e.g. the microphone was refused), or null. */
  problem: string | null;
}

/** Listens while `listening` is on and hands every finished phrase (its alternatives) to `onPhrase`. */
export function useSpeechInput(onPhrase: (alternatives: string[]) => void, lang = "en-US"): SpeechInput {
  const Recognizer = useMemo(() => findSpeechRecognition(), []);
  const [listening, setListening] = useState(false);
  const [problem, setProblem] = useState<string | null>(null);
  const latest = useRef(onPhrase);
  latest.current = onPhrase;

  useEffect(() => {
    if (!listening || !Recognizer) return;
    const recognition = new Recognizer();
    let ended = false;
    recognition.continuous = true;
    recognition.interimResults = false;
    recognition.maxAlternatives = 3;
    recognition.lang = lang;
    recognition.onresult = (event) => {
      for (const alternatives of finalPhrases(event)) latest.current(alternatives);
    };
    recognition.onerror = (event) => {
      if (!FATAL_ERRORS.has(event.error)) return;
      ended = true;
      setProblem("Listening is not possible here (no microphone, or it was not allowed). Please use the buttons.");
      setListening(false);
    };
    // Recognition ends by itself after a pause in speech; it listens on until turned off.
    recognition.onend = () => {
      if (ended) return;
      try {
        recognition.start();
      } catch {
        ended = true;
        setListening(false);
      }
    };
    try {
      recognition.start();
    } catch {
      setProblem("Listening could not start. Please use the buttons.");
      setListening(false);
    }
    return () => {
      ended = true;
      recognition.onend = null;
      recognition.onresult = null;
      recognition.onerror = null;
      recognition.abort();
    };
  }, [listening, Recognizer, lang]);

  const turn = useCallback((on: boolean) => {
    if (on) setProblem(null);
    setListening(on);
  }, []);

  return { supported: Recognizer !== null, listening, setListening: turn, problem };
}
