/// <reference types="vitest/config" />
import { defineConfig } from "vite";
import react from "@vitejs/plugin-react";

// The remotehri server serves client/dist at "/" and the API under /api.
// In development the dev server forwards the server-owned paths to it.
const backend = process.env.REMOTEHRI_BACKEND ?? "http://127.0.0.1:8000";

export default defineConfig({
  plugins: [react()],
  base: "/",
  build: {
    outDir: "dist",
    emptyOutDir: true,
    sourcemap: false,
    // three.js is one lazily loaded chunk of ~550 kB (137 kB gzip), fetched by 6-DoF trials only.
    chunkSizeWarningLimit: 600,
  },
  server: {
    proxy: {
      "/api": { target: backend, changeOrigin: false },
      "/files": { target: backend, changeOrigin: false },
      "/ws": { target: backend, ws: true, changeOrigin: false },
    },
  },
  test: {
    include: ["src/**/*.test.{ts,tsx}"],
    environment: "node",
    restoreMocks: true,
    setupFiles: ["src/test/setup.ts"],
    // Above the async utilities' 10 s deadline (src/test/setup.ts), so a slow wait fails as
    // itself, with its message, not as a test timeout.
    testTimeout: 30_000,
  },
});
