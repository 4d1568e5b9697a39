/** A stand-in for the browser's WebSocket in component tests: records what is sent, lets the test answer. */
export class FakeWebSocket {
  static instances: FakeWebSocket[] = [];
  static readonly CONNECTING = 0;
  static readonly OPEN = 1;
  static readonly CLOSING = 2;
  static readonly CLOSED = 3;

  readyState = 0;
  sent: Record<string, unknown>[] = [];
  closedWith: number | null = null;
  onopen: ((event: unknown) => void) | null = null;
  onmessage: ((event: { data: unknown }) => void) | null = null;
  onclose: ((event: { code: number; reason: string }) => void) | null = null;
  onerror: ((event: unknown) => void) | null = null;

  constructor(readonly url: string) {
    FakeWebSocket.instances.push(this);
  }

  send(data: string): void {
    this.sent.push(JSON.parse(data) as Record<string, unknown>);
  }

  close(code = 1000): void {
    this.closedWith = code;
    this.readyState = 3;
  }

  /** The server accepted the connection. */
  open(): void {
    this.readyState = 1;
    this.onopen?.({});
  }

  /** A message from the server (`v: 1` added). */
  receive(message: object): void {
    this.onmessage?.({ data: JSON.stringify({ v: 1, ...message }) });
  }

  /** The connection closed with `code`. */
  drop(code: number): void {
    this.readyState = 3;
    this.onclose?.({ code, reason: "" });
  }

  /** The input messages sent so far. */
  inputs(): { seq: number; keys: string[]; events: { key: string; down: boolean }[] }[] {
    return this.sent.filter((m) => m.type === "input") as never;
  }

  static install(): () => void {
    FakeWebSocket.instances = [];
    const original = globalThis.WebSocket;
    (globalThis as { WebSocket: unknown }).WebSocket = FakeWebSocket;
    return () => {
      (globalThis as { WebSocket: unknown }).WebSocket = original;
    };
  }
}
