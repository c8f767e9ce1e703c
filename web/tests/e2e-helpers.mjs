// Helpers of the browser test (e2e.mjs): checks, the server it starts, requests with its
// token, a mesh file, and the page actions it repeats.
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { createInterface } from 'node:readline';

export function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
}

/// Polls `probe` until it returns a truthy value (returned) or `seconds` pass.
export async function until(what, seconds, probe) {
  const deadline = Date.now() + seconds * 1000;
  for (;;) {
    const value = await probe();
    if (value) return value;
    if (Date.now() > deadline) throw new Error(`timed out after ${seconds} s waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 200));
  }
}

/// Playwright's Chromium, once the browser, the coactive binary and the built interfaces
/// (`dists`, folders with an index.html) are all there; otherwise `skip(why)`, which exits.
export async function chromiumOrSkip({ chromiumPath, coactive, dists, skip }) {
  for (const dist of dists)
    if (!existsSync(join(dist, 'index.html'))) skip(`the interface is not built (${dist}/index.html is missing: run scripts/build-web.sh)`);
  if (!existsSync(chromiumPath)) skip(`no Chromium at ${chromiumPath} (Debian: apt-get install chromium)`);
  if (!existsSync(coactive)) skip(`no coactive binary at ${coactive}`);
  try {
    return (await import('playwright-core')).chromium;
  } catch (error) {
    return skip(`playwright-core is not installed (cd web && npm ci): ${error.message}`);
  }
}

export const TOKEN = 'e2e-access-token-1';
export const authorised = { Authorization: `Bearer ${TOKEN}` };

/// Starts `coactive serve` (the binary `coactive`, the built interface `dist`) and resolves
/// with its first line of JSON output ({url, open, ...}).
export function startServer(coactive, dist, db, sceneDir) {
  const server = spawn(
    coactive,
    ['serve', '--port', '0', '--json', '--db', db, '--web', dist, '--no-default-session', '--synchronous', 'normal',
      '--scene-dir', sceneDir],
    { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, COACTIVE_TOKEN: TOKEN } },
  );
  server.stderr.on('data', (chunk) => process.stderr.write(`[server] ${chunk}`));
  const url = new Promise((resolveUrl, reject) => {
    const lines = createInterface({ input: server.stdout });
    lines.once('line', (line) => {
      try {
        resolveUrl(JSON.parse(line));
      } catch (error) {
        reject(new Error(`unexpected first line from the server: ${line}`));
      }
    });
    server.once('exit', (code, signal) => reject(new Error(`the server exited early (code ${code}, signal ${signal})`)));
    server.once('error', reject);
  });
  return { server, url };
}

export async function getJson(url) {
  const response = await fetch(url, { headers: authorised });
  check(response.ok, `GET ${url}: HTTP ${response.status}`);
  return response.json();
}

export async function postJson(url, body) {
  const response = await fetch(url, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', ...authorised },
    body: JSON.stringify(body),
  });
  const answer = await response.json();
  check(response.ok, `POST ${url}: HTTP ${response.status}: ${JSON.stringify(answer)}`);
  return answer;
}

/// An ASCII STL of a box centred on the origin with full edge lengths `size`.
export function boxStl(name, size) {
  const corner = (i) => [0, 1, 2].map((axis) => ((i >> axis) & 1 ? 0.5 : -0.5) * size[axis]).join(' ');
  // Two triangles per face, corners numbered by their bits (x: 1, y: 2, z: 4).
  const faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
  const facets = faces.flatMap((f) => [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]);
  const body = facets.map((t) => `facet normal 0 0 0\nouter loop\n${t.map((c) => `vertex ${corner(c)}\n`).join('')}endloop\nendfacet\n`);
  return `solid ${name}\n${body.join('')}endsolid ${name}\n`;
}

/// Clicks "Prefer this" on the second candidate; resolves with the new ranking once shown.
export async function preferSecond(page, before) {
  await page.locator('#candidates li[data-id] >> nth=1').locator('button.prefer').click();
  const after = await page.waitForFunction(
    (old) => {
      const now = window.coactive.ranking();
      return !window.coactive.busy() && now.join() !== old.join() && now;
    },
    before,
    { timeout: 20000 },
  );
  return after.jsonValue();
}

/// Drags the gizmo from its handle by (dx, dy) pixels, in small steps, and releases it.
export async function dragGizmo(page, at, dx, dy) {
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + dx / 2, at.y + dy / 2, { steps: 6 });
  await page.mouse.move(at.x + dx, at.y + dy, { steps: 6 });
  await page.mouse.up();
}
