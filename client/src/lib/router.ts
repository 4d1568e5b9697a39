import { useEffect, useState } from "react";

export type Route = { name: "home" } | { name: "experiment"; slug: string } | { name: "not-found" };

/** `/` → home, `/e/<slug>` (optionally with a trailing slash) → that experiment; so is
 * `/x/<slug>/`, the per-experiment prefix of RemoteHRI's endpoints (its page is this client's
 * unless the server serves RemoteHRI's own build). */
export function matchRoute(pathname: string): Route {
  if (pathname === "/" || pathname === "" || pathname === "/index.html") return { name: "home" };
  const m = /^\/[ex]\/([^/]+)\/?$/.exec(pathname);
  if (m && m[1] !== undefined) {
    try {
      return { name: "experiment", slug: decodeURIComponent(m[1]) };
    } catch {
      return { name: "not-found" };
    }
  }
  return { name: "not-found" };
}

export function experimentPath(slug: string, search = ""): string {
  return `/e/${encodeURIComponent(slug)}${search}`;
}

export interface Location {
  pathname: string;
  search: string;
}

function current(): Location {
  return { pathname: window.location.pathname, search: window.location.search };
}

/** The page's location, following history changes made with `navigate`. */
export function useLocation(): Location {
  const [loc, setLoc] = useState(current);
  useEffect(() => {
    const update = () => setLoc(current());
    window.addEventListener("popstate", update);
    window.addEventListener("remotehri:navigate", update);
    return () => {
      window.removeEventListener("popstate", update);
      window.removeEventListener("remotehri:navigate", update);
    };
  }, []);
  return loc;
}

export function navigate(to: string, replace = false): void {
  if (replace) window.history.replaceState(null, "", to);
  else window.history.pushState(null, "", to);
  window.dispatchEvent(new Event("remotehri:navigate"));
}
