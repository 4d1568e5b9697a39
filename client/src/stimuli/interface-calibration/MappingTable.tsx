import { ActionGlyph } from "./ActionGlyph";
import { labelOf } from "./calibrationKeys";
import { KeyList } from "./KeyLegend";
import type { CalibrationSpec } from "./spec";

interface MappingTableProps {
  spec: CalibrationSpec;
  how?: ((choice: string) => string | null) | undefined;
}

/** The true mapping f (`spec.truth`): each task-level action with the input that does it, and its keys. */
export function MappingTable({ spec, how }: MappingTableProps) {
  return (
    <table className="calibration-legend calibration-mapping" data-testid="calibration-truth">
      <thead>
        <tr>
          <th scope="col">To make the robot</th>
          <th scope="col">Use</th>
          {how ? <th scope="col">With your device</th> : null}
          <th scope="col">Keys</th>
        </tr>
      </thead>
      <tbody>
        {Object.entries(spec.truth).map(([task, phi]) => (
          <tr key={task} data-task={task} data-choice={phi}>
            <th scope="row">
              <ActionGlyph action={task} label={labelOf(spec.labels, task)} size="small" />
              <span>{labelOf(spec.labels, task)}</span>
            </th>
            <td>{labelOf(spec.labels, phi)}</td>
            {how ? <td>{how(phi) ?? "\u2014"}</td> : null}
            <td>
              <KeyList keys={spec.keys} choice={phi} />
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}
