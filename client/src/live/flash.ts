/** How long (ms) a flashed note stays after its last showing. */
export const FLASH_MS = 600;

/**
 * A short-lived text: `show` puts it up (again) for `ms`, after which it clears itself.
 * `onChange` is told whenever the text appears, changes or clears.
 */
export class Flash {
  private current: string | null = null;
  private timer: ReturnType<typeof setTimeout> | null = null;

  constructor(
    private readonly onChange: () => void,
    private readonly ms = FLASH_MS,
  ) {}

  get text(): string | null {
    return this.current;
  }

  show(text: string): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = null;
      this.current = null;
      this.onChange();
    }, this.ms);
    if (text === this.current) return;
    this.current = text;
    this.onChange();
  }

  /** Clears the text at once (a new connection, the end of the trial). */
  clear(): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
    if (this.current === null) return;
    this.current = null;
    this.onChange();
  }
}
