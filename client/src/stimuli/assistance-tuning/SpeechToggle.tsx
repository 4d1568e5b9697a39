import type { SpeechInput } from "./speech";

interface SpeechToggleProps {
  speech: SpeechInput;
  /** The last phrase heard, shown so the participant knows what was understood. */
  heard: string | null;
  disabled: boolean;
}

/** "Say it": turns listening on and off. Only rendered where the browser can listen. */
export function SpeechToggle({ speech, heard, disabled }: SpeechToggleProps) {
  const { listening, setListening, problem } = speech;
  return (
    <div className="tuning-speech">
      <button
        type="button"
        className={listening ? "btn btn-primary tuning-speech-toggle" : "btn btn-secondary tuning-speech-toggle"}
        data-testid="tuning-speech"
        aria-pressed={listening}
        disabled={disabled}
        onClick={() => setListening(!listening)}
      >
        {listening ? "Stop listening" : "Say it"}
      </button>
      <p className="tuning-speech-status" aria-live="polite" data-testid="tuning-speech-status">
        {problem ??
          (listening
            ? "Listening: say “more”, “less”, “a little more” or “a little less”."
            : "Or say what you want after pressing “Say it”.")}
        {listening && heard ? <span className="tuning-speech-heard"> Heard: “{heard}”.</span> : null}
      </p>
    </div>
  );
}
