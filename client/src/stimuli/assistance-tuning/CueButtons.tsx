import { CUE_LABELS, type Cue } from "./cues";

interface CueButtonsProps {
  cues: readonly Cue[];
  /** No more cues are taken (maxCues reached): the buttons stay focusable but do nothing. */
  full: boolean;
  disabled: boolean;
  onCue: (cue: Cue) => void;
}

/** One large button per allowed cue, each with its number key. */
export function CueButtons({ cues, full, disabled, onCue }: CueButtonsProps) {
  return (
    // biome-ignore lint/a11y/useSemanticElements: a <fieldset> would bring its own border, padding and min-width into the CSS grid; role="group" is the same semantics.
    <div className="tuning-cue-grid" role="group" aria-label="Ask for a change in assistance">
      {cues.map((cue, i) => (
        <button
          key={cue}
          type="button"
          className="btn tuning-cue"
          data-testid={`tuning-cue-${cue}`}
          data-cue={cue}
          // aria-disabled, not disabled: focus stays on the button when the last allowed cue is given.
          aria-disabled={full || undefined}
          aria-keyshortcuts={String(i + 1)}
          disabled={disabled}
          onClick={() => {
            if (!full) onCue(cue);
          }}
        >
          {/* biome-ignore lint/a11y/noAriaHiddenOnFocusable: a <kbd> is not focusable (the rule counts the button around it); the button names its key in aria-keyshortcuts */}
          <kbd className="tuning-cue-key" aria-hidden="true">
            {i + 1}
          </kbd>
          <span className="tuning-cue-label">{CUE_LABELS[cue]}</span>
        </button>
      ))}
    </div>
  );
}
