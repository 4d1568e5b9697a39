import { keysOf, labelOf } from "./calibrationKeys";

interface KeyLegendProps {
  choices: readonly string[];
  labels: Readonly<Record<string, string>>;
  keys: Readonly<Record<string, string>>;
}

/** Each interface-level action of the device with the keys that produce it. */
export function KeyLegend({ choices, labels, keys }: KeyLegendProps) {
  return (
    <table className="calibration-legend" data-testid="calibration-legend">
      <thead>
        <tr>
          <th scope="col">Input</th>
          <th scope="col">Keys</th>
        </tr>
      </thead>
      <tbody>
        {choices.map((choice) => (
          <tr key={choice} data-choice={choice}>
            <th scope="row">{labelOf(labels, choice)}</th>
            <td>
              {keysOf(keys, choice).map((k, i) => (
                <span key={k}>
                  {i > 0 ? " or " : null}
                  <kbd>{k}</kbd>
                </span>
              ))}
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}
