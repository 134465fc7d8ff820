// Headless Chromium (Debian's /usr/bin/chromium) through playwright-core from the viewer's node_modules,
// with the flags this machine needs: no sandbox as root, software WebGL (SwiftShader), no background
// traffic to Google's hosts (the network is closed). Shared by the browser test and the demo's screenshot.
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

export async function launchChromium(webDir, executablePath = '/usr/bin/chromium') {
  const { chromium } = await import(pathToFileURL(join(webDir, 'node_modules', 'playwright-core', 'index.mjs')).href);
  return chromium.launch({
    executablePath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', '--disable-background-networking', '--disable-component-update', '--disable-sync',
           '--no-first-run', '--disable-quic'],
  });
}

// Waits until the viewer has no region request in flight and drew points, twice `quietMs` apart.
export async function viewerSettled(page, timeoutMs = 120_000, quietMs = 1000) {
  const t0 = Date.now();
  let last = null;
  for (;;) {
    const s = await page.evaluate(() => window.__viewer?.stats() ?? null);
    if (s && s.in_flight === 0 && s.points_drawn > 0) {
      if (last && last.requests === s.requests) return s;
      last = s;
      await new Promise((r) => setTimeout(r, quietMs));
      continue;
    }
    last = null;
    if (Date.now() - t0 > timeoutMs) throw new Error(`the viewer did not settle within ${timeoutMs} ms`);
    await new Promise((r) => setTimeout(r, 100));
  }
}
