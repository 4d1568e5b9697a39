import type { ClientInfo } from "../api/types";

export function clientInfo(): ClientInfo {
  const w = typeof window === "undefined" ? 0 : Math.round(window.innerWidth);
  const h = typeof window === "undefined" ? 0 : Math.round(window.innerHeight);
  return { user_agent: typeof navigator === "undefined" ? "" : navigator.userAgent, viewport: [w, h] };
}
