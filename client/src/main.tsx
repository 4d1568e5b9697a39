import { createRoot } from "react-dom/client";
import { App } from "./App";
import "./styles.css";

const root = document.getElementById("root");
if (!root) throw new Error("#root is missing from index.html");
// No StrictMode: its doubled effects would start two sessions in development.
createRoot(root).render(<App />);
