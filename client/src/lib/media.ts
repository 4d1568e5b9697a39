/** The `played` ranges of an HTML media element (or anything shaped like it). */
export interface RangesLike {
  readonly length: number;
  start(index: number): number;
  end(index: number): number;
}

/** Seconds of the media that were actually played (overlaps counted once), rounded to ms. */
export function playedSeconds(ranges: RangesLike | null | undefined): number {
  if (!ranges) return 0;
  const spans: Array<[number, number]> = [];
  for (let i = 0; i < ranges.length; i += 1) {
    const s = ranges.start(i);
    const e = ranges.end(i);
    if (Number.isFinite(s) && Number.isFinite(e) && e > s) spans.push([s, e]);
  }
  spans.sort((a, b) => a[0] - b[0]);
  let total = 0;
  let curStart = -Infinity;
  let curEnd = -Infinity;
  for (const [s, e] of spans) {
    if (s > curEnd) {
      if (curEnd > curStart) total += curEnd - curStart;
      curStart = s;
      curEnd = e;
    } else if (e > curEnd) {
      curEnd = e;
    }
  }
  if (curEnd > curStart) total += curEnd - curStart;
  return Math.round(total * 1000) / 1000;
}
