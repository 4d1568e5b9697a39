import type { TurnDisplay } from "./assistanceFeed";

/** Whose turn it is, with a swatch of the boundary's colour; announced politely as it changes. */
export function TurnLine({ turn }: { turn: TurnDisplay }) {
  return (
    <div className="live-turn" data-testid="live-turn" data-turn={turn.turn}>
      <span className="live-turn-swatch" style={{ borderColor: turn.colour }} aria-hidden="true" />
      <p className="live-turn-text" data-testid="live-turn-text" aria-live="polite" aria-atomic="true">
        {turn.text}
      </p>
    </div>
  );
}
