import { keyName } from "../input/keyNames";

/** The on-screen button that presses the request key (chapter 5), for a pointer, a touch or a switch. */
export function ModeRequestButton({ requestKey, onPress }: { requestKey: string; onPress: (key: string) => void }) {
  return (
    <button
      type="button"
      className="btn live-request"
      data-testid="live-mode-request"
      aria-keyshortcuts={requestKey === " " ? "Space" : requestKey}
      onClick={() => onPress(requestKey)}
    >
      <span>Help me choose a mode</span>
      {/* biome-ignore lint/a11y/noAriaHiddenOnFocusable: a <kbd> is not focusable (the rule counts the button around it); the button names its key in aria-keyshortcuts */}
      <kbd aria-hidden="true">{keyName(requestKey)}</kbd>
    </button>
  );
}
