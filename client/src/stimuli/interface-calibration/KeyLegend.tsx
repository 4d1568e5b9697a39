import { keysOf, labelOf } from "./calibrationKeys";

interface KeyLegendProps {
  choices: readonly string[];
  labels: Readonly<Record<string, string>>;
  keys: Readonly<Record<string, string>>;
  /** How each action is produced on the gamepad device (a column of its own); absent: keys only. */
  how?: ((choice: string) => string | null) | undefined;
}

/** The keys that produce `choice`, "↑ or W". */
export function KeyList({ keys, choice }: { keys: Readonly<Record<string, string>>; choice: string }) {
  return (
    <>
      {keysOf(keys, choice).map((k, i) => (
        <span key={k}>
          {i > 0 ? " or " : null}
          <kbd>{k}</kbd>
        </span>
      ))}
    </>
  );
}

/** Each interface-level action of the device, how the device produces it, and the keys that do. */
export function KeyLegend({ choices, labels, keys, how }: KeyLegendProps) {
  return (
    <table className="calibration-legend" data-testid="calibration-legend">
      <thead>
        <tr>
          <th scope="col">Input</th>
          {how ? <th scope="col">With your device</th> : null}
          <th scope="col">Keys</th>
        </tr>
      </thead>
      <tbody>
        {choices.map((choice) => (
          <tr key={choice} data-choice={choice}>
            <th scope="row">{labelOf(labels, choice)}</th>
            {how ? <td>{how(choice) ?? "\u2014"}</td> : null}
            <td>
              <KeyList keys={keys} choice={choice} />
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}
