import { useSyncExternalStore } from "react";
import type { AssistanceDisplay, AssistanceFeed } from "./assistanceFeed";
import { percentLabel } from "./assistanceText";
import { ASSISTANCE_COLOUR } from "./assistanceLook";
import { TurnLine } from "./TurnLine";

type Source = Pick<AssistanceFeed, "subscribe" | "current">;

/** The robot's assistance in a shared-control trial: whose turn it is (chapter 6), how much it helps (alpha) and the goal it infers. */
export function AssistancePanel({ feed }: { feed: Source }) {
  const display = useSyncExternalStore(feed.subscribe, feed.current);
  return <AssistanceView display={display} />;
}

export function AssistanceView({ display }: { display: AssistanceDisplay }) {
  const { alphaPercent, goal, note, hasInterface, blends, turn } = display;
  const alphaText = percentLabel(alphaPercent);
  return (
    <section className="live-assistance" aria-labelledby="live-assistance-title" data-testid="live-assistance">
      <h2 className="live-assistance-title" id="live-assistance-title">
        Robot assistance
      </h2>
      {turn ? <TurnLine turn={turn} /> : null}
      {blends ? (
        <div className="live-assistance-alpha">
          {/* biome-ignore lint/a11y/useSemanticElements: a <meter> draws the browser's own bar, which cannot show the track's goal colours; role="meter" is the same semantics. */}
          <div
            className="live-assistance-track"
            role="meter"
            aria-label="How much the robot steers"
            aria-valuemin={0}
            aria-valuemax={100}
            aria-valuenow={alphaPercent}
            aria-valuetext={alphaText}
            data-testid="live-assistance-alpha"
          >
            <div className="live-assistance-fill" style={{ width: `${alphaPercent}%`, background: ASSISTANCE_COLOUR }} />
          </div>
          <span className="live-assistance-value" aria-hidden="true">
            {alphaText}
          </span>
        </div>
      ) : null}
      <p className="live-assistance-goal" data-testid="live-assistance-goal" data-goal-index={goal?.index ?? ""}>
        <span className="live-swatch ring" style={{ color: ASSISTANCE_COLOUR }} aria-hidden="true" />
        Inferred goal:{" "}
        {goal ? (
          <>
            <strong>{goal.name}</strong> <span className="live-assistance-p">(p = {percentLabel(goal.percent)})</span>
          </>
        ) : (
          <span className="live-assistance-p">none yet</span>
        )}
      </p>
      {hasInterface ? (
        <p className="live-assistance-note" data-testid="live-assistance-note" aria-live="polite">
          {note ?? "\u00a0"}
        </p>
      ) : null}
    </section>
  );
}
