// Playwright: the built web app (vite preview of web/dist) in Debian's Chromium, rendering WebGL2 on
// SwiftShader (no GPU on the test machines). `npx playwright install` cannot download browsers here.
// MF_E2E_PORT: serve on another port (a private run beside another one); MF_WEB_OUT / MF_WASM_DIST
// (web/vite.config.js) build and serve a private dist with a private wasm build.
// Tests on the shared meshes (igea, fandisk: extended.spec.js) run only when ../shared/meshes exists.
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { defineConfig } from '@playwright/test';

const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const port = Number(process.env.MF_E2E_PORT) || 4173;

export default defineConfig({
  testDir: '.',
  testMatch: '*.spec.js',
  outputDir: path.join(repoDir, 'build/e2e-results'),
  timeout: 180_000,                 // a solve on SwiftShader's machine can take a while; 2 cores are shared
  expect: { timeout: 60_000 },
  workers: 1,
  fullyParallel: false,
  retries: 0,
  reporter: 'list',
  use: {
    browserName: 'chromium',
    baseURL: `http://127.0.0.1:${port}`,
    headless: true,
    viewport: { width: 1280, height: 800 },
    deviceScaleFactor: 1,
    launchOptions: {
      executablePath: '/usr/bin/chromium',
      args: [
        '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox',
        '--disable-background-networking', '--disable-component-update', '--disable-default-apps',
        '--disable-sync', '--no-first-run', '--disable-features=Translate,MediaRouter',
      ],
    },
  },
  webServer: {
    command: `npx vite build --config web/vite.config.js --logLevel warn && ` +
      `npx vite preview --config web/vite.config.js --host 127.0.0.1 --port ${port} --strictPort --bypass-lock`,
    cwd: repoDir,
    url: `http://127.0.0.1:${port}/`,
    reuseExistingServer: !process.env.CI,
    timeout: 180_000,
    stdout: 'ignore',
    stderr: 'pipe',
  },
});
