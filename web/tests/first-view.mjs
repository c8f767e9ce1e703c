// The interface's first view, measured (docs/benchmarks.md, *The interface in a browser*).
//
//   node web/tests/first-view.mjs [--coactive build/coactive] [--chromium /usr/bin/chromium] [--pages 5]
//                                 [--candidates 60] [--web web/dist] [--reference DIR] [--cold]
//
// Starts `coactive serve` with the interface of --web on a scratch database holding a session
// on the default scene (and, with --reference, a second server with another built interface,
// a reference measured in the same run), then opens `--pages` pages of each in turn, the two
// alternating page by page, in one headless Chromium at 1360 x 820 (its first page is the cold
// one); with --cold every page is opened in a browser started for it. Prints, per page, the
// page's own clock from the navigation's start to the three candidates listed and a frame
// drawn with the robot in it (an interface that does not count its frames: the next frame after
// the robot was loaded); then the medians. Exits 77 when Chromium, playwright-core or the
// built interface is missing.
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromiumOrSkip, postJson, startServer } from './e2e-helpers.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const webRoot = resolve(here, '..');
function option(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}
const coactive = resolve(option('coactive', join(webRoot, '..', 'build', 'coactive')));
const chromiumPath = option('chromium', '/usr/bin/chromium');
const pages = Number(option('pages', '5'));
const candidates = Number(option('candidates', '60'));
const cold = process.argv.includes('--cold');
const interfaces = [['interface', resolve(option('web', join(webRoot, 'dist')))]];
if (option('reference', '')) interfaces.push(['reference', resolve(option('reference', ''))]);

function skip(why) {
  console.log(`SKIPPED: ${why}`);
  process.exit(77);
}
const chromium = await chromiumOrSkip({ chromiumPath, coactive, dists: interfaces.map(([, dir]) => dir), skip });

const median = (values) => {
  const sorted = [...values].sort((a, b) => a - b);
  const middle = Math.floor(sorted.length / 2);
  return sorted.length % 2 ? sorted[middle] : (sorted[middle - 1] + sorted[middle]) / 2;
};
const scratch = mkdtempSync(join(tmpdir(), 'coactive-first-view-'));
const servers = [];
let browser;
try {
  const targets = [];
  for (const [name, dir] of interfaces) {
    const { server, url } = startServer(coactive, dir, join(scratch, `${name}.db`), scratch);
    servers.push(server);
    const started = await url;
    await postJson(`${started.url}/api/sessions`, { user: 'first-view', candidates });
    targets.push({ name, open: started.open, seconds: [] });
  }
  const launch = () => chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  browser = await launch();
  for (let i = 0; i < pages; ++i)
    for (const target of targets) {
      if (cold && (i > 0 || target !== targets[0])) {
        await browser.close();
        browser = await launch();
      }
      const page = await browser.newPage({ viewport: { width: 1360, height: 820 } });
      await page.goto(target.open);
      const shown = await page.waitForFunction(() => window.coactive && window.coactive.ready && window.coactive.ranking().length >= 3 &&
        window.coactive.robotJoints() > 0 && (!window.coactive.robotDrawn || window.coactive.robotDrawn()) &&
        document.querySelectorAll('#candidates li[data-id]').length === 3 && performance.now(),
      null, { timeout: 120000, polling: 10 });
      let seconds = (await shown.jsonValue()) / 1000;
      // An interface that does not count its frames (an older build as the reference): the
      // end of the frame after the one that began once the robot was loaded.
      if (await page.evaluate(() => !window.coactive.robotDrawn))
        seconds = (await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(() => done(performance.now())))))) / 1000;
      target.seconds.push(seconds);
      console.log(`page ${i + 1}${i === 0 || cold ? ' (cold)' : ''}, ${target.name}: first view ${seconds.toFixed(2)} s`);
      await page.close();
    }
  for (const { name, seconds } of targets)
    console.log(cold ? `${name}: cold pages, median ${median(seconds).toFixed(2)} s (${seconds.map((v) => v.toFixed(2)).join(', ')})`
      : `${name}: first page ${seconds[0].toFixed(2)} s, median of the others ${seconds.length > 1 ? median(seconds.slice(1)).toFixed(2) : '-'} s`);
} finally {
  if (browser) await browser.close();
  for (const server of servers) server.kill('SIGTERM');
  rmSync(scratch, { recursive: true, force: true });
}
