import { matchRoute, useLocation } from "./lib/router";
import { ExperimentPicker } from "./session/ExperimentPicker";
import { SessionRunner } from "./session/SessionRunner";

export function App() {
  const { pathname, search } = useLocation();
  const route = matchRoute(pathname);
  return (
    <main className="page" id="main">
      {route.name === "home" ? (
        <ExperimentPicker search={search} />
      ) : route.name === "experiment" ? (
        <SessionRunner key={route.slug} slug={route.slug} search={search} />
      ) : (
        <section data-testid="not-found">
          <h1>Page not found</h1>
          <p>
            <a href="/">Go to the start page</a>
          </p>
        </section>
      )}
    </main>
  );
}
