interface ProgressBarProps {
  index: number;
  count: number;
}

export function ProgressBar({ index, count }: ProgressBarProps) {
  const safeCount = Math.max(0, count);
  const value = Math.min(Math.max(0, index), safeCount);
  const percent = safeCount > 0 ? (value / safeCount) * 100 : 0;
  const text = safeCount > 0 ? `Step ${Math.min(value + 1, safeCount)} of ${safeCount}` : "";
  return (
    <div className="progress">
      <div
        className="progress-track"
        role="progressbar"
        data-testid="progress"
        aria-label="Progress through the study"
        aria-valuemin={0}
        aria-valuemax={safeCount}
        aria-valuenow={value}
        aria-valuetext={text}
      >
        <div className="progress-fill" style={{ width: `${percent}%` }} />
      </div>
      <span className="progress-text" aria-hidden="true">
        {text}
      </span>
    </div>
  );
}
