/**
 * A task-level action a drawn (Sec. 4.4.2.1: "the user was shown a graphical depiction of a"):
 * the robot and the direction it moves along the active mode's axis, or the row of control
 * modes and the step to the next or previous one. Other actions have no glyph.
 */
import type { JSX } from "react";
import { MOVE_NEG, MOVE_POS } from "../../input/mapping";
import { MODE_NEXT, MODE_PREV } from "../../input/modes";

const ARROW = "calibration-glyph-arrow";

function Move({ sign }: { sign: 1 | -1 }) {
  const tip = 60 + sign * 48;
  return (
    <>
      <line className="calibration-glyph-axis" x1={8} x2={112} y1={30} y2={30} />
      <circle className="calibration-glyph-robot" cx={60} cy={30} r={11} />
      <line className={ARROW} x1={60 + sign * 14} x2={tip - sign * 8} y1={30} y2={30} />
      <polygon className={ARROW} points={`${tip},30 ${tip - sign * 12},22 ${tip - sign * 12},38`} />
      {/* The sign, drawn (no text: the glyph's name is its aria-label). */}
      <line className="calibration-glyph-sign" x1={54} x2={66} y1={52} y2={52} />
      {sign > 0 ? <line className="calibration-glyph-sign" x1={60} x2={60} y1={46} y2={58} /> : null}
    </>
  );
}

function Modes({ step }: { step: 1 | -1 }) {
  const xs = [22, 60, 98];
  const from = step > 0 ? 0 : 1;
  const to = from + step;
  const [a, b] = [xs[from] ?? 0, xs[to] ?? 0];
  const bend = `M ${a} 16 Q ${(a + b) / 2} -2 ${b} 16`;
  return (
    <>
      {xs.map((x, i) => (
        <rect
          className={i === from ? "calibration-glyph-mode active" : "calibration-glyph-mode"}
          x={x - 14}
          y={22}
          width={28}
          height={24}
          rx={4}
          key={x}
        />
      ))}
      <path className={`${ARROW} calibration-glyph-curve`} d={bend} />
      <polygon className={ARROW} points={`${b},20 ${b - step * 9},10 ${b + step * 2},9`} />
    </>
  );
}

const GLYPHS: Readonly<Record<string, () => JSX.Element>> = {
  [MOVE_POS]: () => <Move sign={1} />,
  [MOVE_NEG]: () => <Move sign={-1} />,
  [MODE_NEXT]: () => <Modes step={1} />,
  [MODE_PREV]: () => <Modes step={-1} />,
};

/** The glyph of task-level action `action` (described by `label`), or nothing for any other. */
export function ActionGlyph({ action, label, size = "large" }: { action: string; label: string; size?: "large" | "small" }) {
  const glyph = GLYPHS[action];
  if (!glyph) return null;
  return (
    <svg
      className={`calibration-glyph calibration-glyph-${size}`}
      viewBox="0 0 120 60"
      role="img"
      aria-label={label}
      data-testid="calibration-glyph"
      data-glyph={action}
    >
      {glyph()}
    </svg>
  );
}
