import { useId, useLayoutEffect, useRef } from "react";

interface ContinuationProps {
  mode: "button" | "anyKey";
  label: string;
  onContinue: () => void;
  disabled?: boolean;
  /** Shown beside the button, e.g. why it is not enabled yet. */
  hint?: string | null;
}

const IGNORED_KEYS = new Set([
  "Tab",
  "Shift",
  "Control",
  "Alt",
  "AltGraph",
  "Meta",
  "CapsLock",
  "NumLock",
  "ScrollLock",
  "Fn",
  "OS",
  "Dead",
  "Unidentified",
]);

/** True for key presses that mean "continue" in an `anyKey` trial. */
export function isContinueKey(
  event: Pick<KeyboardEvent, "key" | "repeat" | "ctrlKey" | "metaKey" | "altKey" | "defaultPrevented">,
  target: EventTarget | null,
): boolean {
  if (event.repeat || event.defaultPrevented || event.ctrlKey || event.metaKey || event.altKey) return false;
  if (IGNORED_KEYS.has(event.key) || event.key.startsWith("Audio") || event.key.startsWith("Media")) return false;
  if (target instanceof HTMLElement) {
    // Typing into a field, or activating a button or link, is not "any key".
    const tag = target.tagName;
    if (["INPUT", "TEXTAREA", "SELECT", "BUTTON", "A", "VIDEO", "AUDIO"].includes(tag) || target.isContentEditable) return false;
  }
  return true;
}

/** The way on to the next trial: a button, or "press any key" (the hint is a button too, for touch screens). */
export function Continuation({ mode, label, onContinue, disabled = false, hint }: ContinuationProps) {
  const latest = useRef(onContinue);
  latest.current = onContinue;

  // A layout effect: the key listener is in place in the same commit that enables the
  // control, so a key pressed as soon as it shows enabled is never lost (a passive effect
  // ran later, and a test's key press right after the enabling render did nothing).
  useLayoutEffect(() => {
    if (mode !== "anyKey" || disabled) return;
    const onKey = (event: KeyboardEvent) => {
      if (!isContinueKey(event, event.target)) return;
      event.preventDefault();
      latest.current();
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [mode, disabled]);

  const hintId = `${useId().replace(/[^A-Za-z0-9_-]/g, "")}-hint`;
  const text = mode === "anyKey" ? "Press any key to continue" : label;
  return (
    <div className="continuation-row">
      {hint ? (
        <p className="continuation-hint" id={hintId} data-testid="continue-hint" aria-live="polite">
          {hint}
        </p>
      ) : null}
      <button
        type="button"
        className={mode === "anyKey" ? "btn btn-primary any-key" : "btn btn-primary"}
        data-testid="continue"
        data-continue-with={mode}
        disabled={disabled}
        aria-describedby={hint ? hintId : undefined}
        onClick={() => onContinue()}
      >
        {text}
      </button>
    </div>
  );
}
