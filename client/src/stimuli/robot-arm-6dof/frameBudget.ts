/**
 * Whether a painter keeps up, judged once near the start of a trial: the median duration of
 * the frames after a warm-up (shader compilation, first uploads) against a budget. WebGL
 * without a GPU (a software rasteriser) can take ten times a frame's time; the 2-D drawing
 * shows the same at full rate, and deciding early means the picture changes only once.
 */
export class FrameBudget {
  private readonly samples: number[] = [];
  private seen = 0;
  private verdict: boolean | null = null;

  constructor(
    readonly budgetMs = 30,
    readonly warmUp = 3,
    readonly sampleCount = 10,
  ) {}

  /** Records one frame's duration (ms); false once the frames measured were too slow (and from then on). */
  record(ms: number): boolean {
    if (this.verdict !== null) return this.verdict;
    this.seen += 1;
    if (this.seen <= this.warmUp) return true;
    this.samples.push(ms);
    if (this.samples.length < this.sampleCount) return true;
    this.verdict = this.median() <= this.budgetMs;
    return this.verdict;
  }

  /** The median of the frames measured so far (ms), NaN before any. */
  median(): number {
    if (this.samples.length === 0) return NaN;
    const sorted = [...this.samples].sort((a, b) => a - b);
    const mid = sorted.length >> 1;
    return sorted.length % 2 ? (sorted[mid] as number) : ((sorted[mid - 1] as number) + (sorted[mid] as number)) / 2;
  }
}
