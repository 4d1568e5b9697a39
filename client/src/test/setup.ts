import { configure } from "@testing-library/react";

// findBy* and waitFor give up after 1 s by default: on a loaded CI machine a render after a
// lazily loaded stimulus takes longer. A passing wait returns as soon as it holds, so a
// generous deadline costs nothing.
configure({ asyncUtilTimeout: 10_000 });

// jsdom has no layout: stub what the client calls for scrolling.
if (typeof window !== "undefined") {
  window.scrollTo = () => undefined;
}
