import { useEffect, useState } from "react";

interface CountdownProps {
  /** The time the prompt has (s); the countdown starts when it mounts (key it by prompt). */
  seconds: number;
}

const TICK_MS = 100;

/** The seconds left for the prompt shown, as a number and a shrinking bar. */
export function Countdown({ seconds }: CountdownProps) {
  const [startedAt] = useState(() => performance.now());
  const [now, setNow] = useState(startedAt);

  useEffect(() => {
    const timer = setInterval(() => setNow(performance.now()), TICK_MS);
    return () => clearInterval(timer);
  }, []);

  const left = Math.max(0, seconds - (now - startedAt) / 1000);
  const share = seconds > 0 ? left / seconds : 0;
  return (
    <div className="calibration-countdown" data-testid="calibration-countdown" role="timer" aria-label="Time left">
      <span className="calibration-countdown-number">{Math.ceil(left)} s</span>
      <span className="calibration-countdown-track" aria-hidden="true">
        <span className="calibration-countdown-fill" style={{ width: `${share * 100}%` }} />
      </span>
    </div>
  );
}
