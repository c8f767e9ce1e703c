// End-to-end test of the browser interface in a real, headless Chromium.
//
//   node web/tests/e2e.mjs [--coactive build/coactive] [--screenshot ui.png] [--chromium /usr/bin/chromium]
//
// Starts `coactive serve --port 0 --json` on a scratch database, opens the interface, waits for
// the three top candidates, prefers the second one (the ranking must change and the re-rank
// event be stored), drags the waypoint gizmo of the top trajectory (a waypoint event must be
// stored, or the re-plan failure be shown in the error banner) and saves a screenshot.
// Exits 77 (skipped) when Chromium, playwright-core or the built interface is missing.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createInterface } from 'node:readline';

const SKIP = 77;
const here = dirname(fileURLToPath(import.meta.url));
const webRoot = resolve(here, '..');

function option(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

const coactive = resolve(option('coactive', process.env.COACTIVE_CLI || join(webRoot, '..', 'build', 'coactive')));
const screenshot = option('screenshot', process.env.COACTIVE_UI_SCREENSHOT || '');
const chromiumPath = option('chromium', process.env.CHROMIUM || '/usr/bin/chromium');
const dist = resolve(option('web', join(webRoot, 'dist')));

function skip(why) {
  console.log(`SKIPPED: ${why}`);
  process.exit(SKIP);
}

const started = Date.now();
const log = (message) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s] ${message}`);

if (!existsSync(join(dist, 'index.html'))) skip(`the interface is not built (${dist}/index.html is missing: run scripts/build-web.sh)`);
if (!existsSync(chromiumPath)) skip(`no Chromium at ${chromiumPath} (Debian: apt-get install chromium)`);
if (!existsSync(coactive)) skip(`no coactive binary at ${coactive}`);
let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (error) {
  skip(`playwright-core is not installed (cd web && npm ci): ${error.message}`);
}

function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
}

/// Polls `probe` until it returns a truthy value (returned) or `seconds` pass.
async function until(what, seconds, probe) {
  const deadline = Date.now() + seconds * 1000;
  for (;;) {
    const value = await probe();
    if (value) return value;
    if (Date.now() > deadline) throw new Error(`timed out after ${seconds} s waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 200));
  }
}

/// Starts the server and resolves with its URL (the first line of its JSON output).
function startServer(db) {
  const server = spawn(
    coactive,
    ['serve', '--port', '0', '--json', '--db', db, '--web', dist, '--candidates', '12', '--synchronous', 'normal'],
    { stdio: ['ignore', 'pipe', 'pipe'] },
  );
  server.stderr.on('data', (chunk) => process.stderr.write(`[server] ${chunk}`));
  const url = new Promise((resolveUrl, reject) => {
    const lines = createInterface({ input: server.stdout });
    lines.once('line', (line) => {
      try {
        resolveUrl(JSON.parse(line).url);
      } catch (error) {
        reject(new Error(`unexpected first line from the server: ${line}`));
      }
    });
    server.once('exit', (code, signal) => reject(new Error(`the server exited early (code ${code}, signal ${signal})`)));
    server.once('error', reject);
  });
  return { server, url };
}

async function getJson(url) {
  const response = await fetch(url);
  check(response.ok, `GET ${url}: HTTP ${response.status}`);
  return response.json();
}

const scratch = mkdtempSync(join(tmpdir(), 'coactive-e2e-'));
const { server, url: urlPromise } = startServer(join(scratch, 'e2e.db'));
let browser;
let failed = false;
try {
  const url = await urlPromise;
  log(`server at ${url}`);
  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  log('browser started');
  const page = await browser.newPage({ viewport: { width: 1360, height: 820 } });
  const pageErrors = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  page.on('console', (message) => {
    if (message.type() === 'error') console.log(`[browser] ${message.text()}`);
  });
  await page.goto(url);
  log('page loaded');

  // Three candidates, listed and drawn.
  await page.waitForFunction(() => window.coactive && window.coactive.ready && window.coactive.ranking().length >= 3, null, { timeout: 60000 });
  await page.waitForSelector('#candidates li[data-id] >> nth=2');
  check((await page.locator('#candidates li[data-id]').count()) === 3, 'three candidates are listed');
  const sessionId = await page.evaluate(() => window.coactive.state.sessionId);
  const before = await page.evaluate(() => window.coactive.ranking());
  log(`session ${sessionId}, top three ${before.slice(0, 3).join(', ')}`);
  check(!(await page.locator('#error').isVisible()), 'no error banner on load');

  // Prefer the second candidate: the ranking changes and the re-rank event is stored.
  const second = before[1];
  await page.locator('#candidates li[data-id] >> nth=1').locator('button.prefer').click();
  const after = await page.waitForFunction(
    (old) => {
      const now = window.coactive.ranking();
      return !window.coactive.busy() && now.join() !== old.join() && now;
    },
    before,
    { timeout: 20000 },
  );
  const reranked = await after.jsonValue();
  log(`after preferring ${second}: top three ${reranked.slice(0, 3).join(', ')}`);
  const shown = await page.locator('#candidates li[data-id]').evaluateAll((items) => items.map((li) => li.dataset.id));
  check(shown.join() === reranked.slice(0, 3).join(), 'the list shows the new ranking');
  check((await page.locator('#count-rerank').textContent()) === '1', 'the panel counts one re-rank feedback');
  let { events } = await getJson(`${url}/api/sessions/${sessionId}/events`);
  check(events.some((e) => e.kind === 'rerank' && e.chosen === second && e.top === before[0]), 'the re-rank event is stored');

  // Drag the waypoint gizmo of the top trajectory and release: a correction is submitted.
  await page.evaluate(() => window.coactive.setPlaying(false));
  const top = reranked[0];
  const n = await page.evaluate((id) => window.coactive.state.trajectories.get(id).waypoints.length, top);
  const index = Math.floor(n / 2);
  const at = await page.evaluate((i) => window.coactive.waypointScreenPosition(i), index);
  log(`dragging waypoint ${index} of ${top} from (${at.x.toFixed(0)}, ${at.y.toFixed(0)})`);
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + 12, at.y - 18, { steps: 6 });
  await page.mouse.move(at.x + 25, at.y - 35, { steps: 6 });
  await page.mouse.up();
  const outcome = await until('a waypoint event or an error banner', 40, async () => {
    const stored = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events;
    if (stored.some((e) => e.kind === 'waypoint')) return 'waypoint';
    if (await page.locator('#error').isVisible()) return 'error';
    return null;
  });
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 20000 });
  if (outcome === 'waypoint') {
    ({ events } = await getJson(`${url}/api/sessions/${sessionId}/events`));
    const event = events.find((e) => e.kind === 'waypoint');
    check(event.top === top, `the corrected trajectory is the top one (${event.top})`);
    const ranking = await page.evaluate(() => window.coactive.ranking());
    check(ranking.includes(event.chosen), `the corrected trajectory ${event.chosen} is in the ranking`);
    check((await page.locator('#count-waypoint').textContent()) === '1', 'the panel counts one waypoint feedback');
    log(`waypoint correction stored: ${event.chosen}; top three now ${ranking.slice(0, 3).join(', ')}`);
  } else {
    const message = await page.locator('#error-text').textContent();
    check(message.length > 0, 'the error banner names the failure');
    log(`re-plan failure shown: ${message}`);
  }

  check(pageErrors.length === 0, `no script errors in the page (${pageErrors.join('; ')})`);
  if (screenshot) {
    mkdirSync(dirname(resolve(screenshot)), { recursive: true });
    await page.evaluate(() => window.coactive.setPlaying(true));
    await page.waitForTimeout(1200);
    await page.screenshot({ path: screenshot });
    log(`screenshot saved to ${screenshot}`);
  }
  log('passed');
} catch (error) {
  failed = true;
  console.error(`FAILED: ${error.stack || error.message}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  if (server.exitCode === null) {
    const exited = new Promise((r) => server.once('exit', r));
    server.kill('SIGTERM');
    const timer = setTimeout(() => server.kill('SIGKILL'), 5000);
    await exited;
    clearTimeout(timer);
  }
  rmSync(scratch, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
