import type { FrameScheduler } from "../live/assistanceFeed";

/** Animation frames that run when the test says so (`run`: one frame). */
export function manualFrames(): FrameScheduler & { run(): void; readonly pending: number } {
  let nextHandle = 1;
  const queue = new Map<number, () => void>();
  return {
    request(callback) {
      const handle = nextHandle++;
      queue.set(handle, callback);
      return handle;
    },
    cancel(handle) {
      queue.delete(handle);
    },
    run() {
      const callbacks = [...queue.values()];
      queue.clear();
      for (const callback of callbacks) callback();
    },
    get pending() {
      return queue.size;
    },
  };
}
