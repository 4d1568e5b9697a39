import { createContext } from "react";

/**
 * The study's name, from the page shell (SessionRunner). Every participant page has exactly one
 * h1 naming it: a trial's own title when it has one, else this name (see Header).
 */
export const StudyNameContext = createContext<string | null>(null);
