// jsdom has no layout: stub what the client calls for scrolling.
if (typeof window !== "undefined") {
  window.scrollTo = () => undefined;
}
