// End-to-end test of the browser interface in a real, headless Chromium.
//
//   node web/tests/e2e.mjs [--coactive build/coactive] [--screenshot ui.png] [--chromium /usr/bin/chromium]
//
// Starts `coactive serve --port 0 --json` on a scratch database and creates a session on the
// default scene plus a fruit bowl given as an STL mesh, opens the interface, checks that the
// bowl is drawn from its mesh file (not as a marker) at its pose and scale, waits for the three
// top candidates, prefers the second one (the ranking must change and the re-rank event be
// stored), drags the waypoint gizmo of the top trajectory (mid-drag the arm must be drawn at the
// previewed configuration; a waypoint event must be stored that leaves the path as it was 5 or
// more waypoints away, or the failure be shown in the error banner), drags it far out of the
// arm's reach (the previews must say so, the correction not be sent, the banner say why,
// nothing be stored and the gizmo go back; sent directly the server answers 422), prefers a candidate again (the interface still works), saves a screenshot, then
// exports the model through its link and starts a new session from the file. The
// server runs with an access token (COACTIVE_TOKEN): a request without it must get 401, the
// page is opened at the address the server prints (?token=...), takes the token out of the
// address bar and sends it with every request, the robot's URDF included.
// Exits 77 (skipped) when Chromium, playwright-core or the built interface is missing.
import { mkdtempSync, readFileSync, rmSync, mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { TOKEN, boxStl, check, chromiumOrSkip, dragGizmo, getJson, postJson, preferSecond, startServer, until } from './e2e-helpers.mjs';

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

const chromium = await chromiumOrSkip({ chromiumPath, coactive, dists: [dist], skip });

const scratch = mkdtempSync(join(tmpdir(), 'coactive-e2e-'));
// The scene posted below names a mesh file of the scratch folder: the server may read it.
const { server, url: urlPromise } = startServer(coactive, dist, join(scratch, 'e2e.db'), scratch);
let browser;
let failed = false;
try {
  const started = await urlPromise;
  const url = started.url;
  log(`server at ${url}`);
  check(started.token_required === true && started.open === `${url}/?token=${TOKEN}`,
    `the server says it needs its token and prints the address to open (${JSON.stringify(started)})`);
  const anonymous = await fetch(`${url}/api/sessions`);
  check(anonymous.status === 401, `a request without the token gets 401 (HTTP ${anonymous.status})`);
  const page0 = await fetch(`${url}/`);
  check(page0.ok, `the interface's files are served without the token (HTTP ${page0.status})`);

  // The session: the default scene with a fruit bowl on the table's far corner, given as an
  // STL mesh drawn 1.5 times longer along x than the file.
  const bowlFile = join(scratch, 'fruit-bowl.stl');
  writeFileSync(bowlFile, boxStl('fruit_bowl', [0.12, 0.12, 0.06]));
  const scene = JSON.parse(readFileSync(join(webRoot, '..', 'scenes', 'default.json'), 'utf8'));
  const bowlPosition = [1.1, 0.55, 0.781];
  scene.objects.push({
    name: 'fruit_bowl',
    shape: { type: 'mesh', file: bowlFile, scale: [1.5, 1, 1] },
    pose: { position: bowlPosition, orientation: [0, 0, 0, 1] },
    attributes: ['fragile'],
  });
  const created = await postJson(`${url}/api/sessions`, { user: 'e2e', candidates: 12, scene });
  log(`session ${created.id} created`);
  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  log('browser started');
  const page = await browser.newPage({ viewport: { width: 1360, height: 820 } });
  const pageErrors = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  // The interface fetches the trajectories it draws, never every candidate of a task at once.
  const wholeSets = [];
  page.on('request', (request) => { if (request.url().includes('trajectories=1')) wholeSets.push(request.url()); });
  let robotLoads = 0;
  page.on('request', (request) => { if (request.url().includes('/robot.urdf')) robotLoads += 1; });
  page.on('console', (message) => {
    if (message.type() === 'error') console.log(`[browser] ${message.text()}`);
  });
  // The first view: from navigation to the three candidates listed and drawn and the robot
  // drawn (logged, not asserted: docs/benchmarks.md records it), against fetching the same API
  // documents directly in the same run.
  await page.goto(started.open);
  log('page loaded');

  // Three candidates, listed and drawn; the first view's time is the page's own clock (from
  // the navigation's start) when the list and the robot are both there.
  const shownAt = await page.waitForFunction(() => window.coactive && window.coactive.ready && window.coactive.ranking().length >= 3 &&
    window.coactive.robotJoints() > 0 && window.coactive.robotDrawn() && document.querySelectorAll('#candidates li[data-id]').length === 3 && performance.now(),
  null, { timeout: 60000, polling: 10 });
  const firstView = (await shownAt.jsonValue()) / 1000;
  await page.waitForSelector('#candidates li[data-id] >> nth=2');
  check((await page.locator('#candidates li[data-id]').count()) === 3, 'three candidates are listed');
  check(!page.url().includes('token'), `the token is taken out of the address bar (${page.url()})`);
  const fetchStart = Date.now();
  {
    const auth = { headers: { Authorization: `Bearer ${TOKEN}` } };
    const id = created.id;
    await (await fetch(`${url}/api/sessions/${id}`, auth)).json();
    const doc = await (await fetch(`${url}/api/sessions/${id}/tasks/0`, auth)).json();
    await Promise.all(doc.ranking.slice(0, 3).map(async (r) => (await fetch(`${url}/api/sessions/${id}/tasks/0/trajectories/${r.id}`, auth)).json()));
    await (await fetch(`${url}/api/sessions/${id}/robot.urdf?task=0`, auth)).text();
  }
  log(`timing: first view ${firstView.toFixed(2)} s; the same API documents fetched directly ${((Date.now() - fetchStart) / 1000).toFixed(3)} s`);
  // Only the watched path is numbered (the first, every fifth and the last waypoint).
  await page.waitForFunction(() => [...document.querySelectorAll('.label.waypoint')].some((e) => /^\d+$/.test(e.textContent)), null, { timeout: 10000 });
  const numbers = await page.locator('.label.waypoint').allTextContents();
  const watchedLength = await page.evaluate(() => window.coactive.state.trajectories.get(window.coactive.selected()).waypoints.length);
  const expectedNumbers = Math.floor((watchedLength - 1) / 5) + 1 + ((watchedLength - 1) % 5 ? 1 : 0);
  check(numbers.filter((t) => /^\d+$/.test(t)).length === expectedNumbers,
    `only the watched path's waypoints are numbered (${numbers.filter((t) => /^\d+$/.test(t)).length} numbers for ${watchedLength} waypoints)`);
  check((await page.locator('#view-legend-list li').count()) === 5, 'the 3-D view has a legend of the paths, the goal and the gizmo');
  log(`robot drawn with ${await page.evaluate(() => window.coactive.robotJoints())} joints (its URDF fetched with the token)`);
  const sessionId = await page.evaluate(() => window.coactive.state.sessionId);
  check(sessionId === created.id, `the interface opened the session (${sessionId})`);
  const before = await page.evaluate(() => window.coactive.ranking());
  log(`session ${sessionId}, top three ${before.slice(0, 3).join(', ')}`);
  // Before any feedback the fresh TPP model scores every candidate 0: the rows say so.
  const untaught = await page.locator('#candidates li .score').allTextContents();
  check(untaught.length === 3 && untaught.every((text) => text === 'not scored yet'),
    `before any feedback the rows say the candidates are not scored yet (${untaught.join(' | ')})`);

  // The bowl is drawn from its mesh file, at its pose and scale; no object is a marker.
  await page.waitForFunction(() => window.coactive.sceneObjects().every((o) => o.drawn !== 'loading'), null, { timeout: 20000 });
  const drawn = await page.evaluate(() => window.coactive.sceneObjects());
  const bowl = drawn.find((o) => o.name === 'fruit_bowl');
  check(bowl && bowl.type === 'mesh' && bowl.drawn === 'mesh', `the bowl is drawn as a mesh (${JSON.stringify(bowl)})`);
  const markers = drawn.filter((o) => o.drawn === 'marker').map((o) => o.name);
  check(markers.length === 0, `no object is drawn as a marker (${markers.join(', ')})`);
  check(drawn.length === scene.objects.length + 1, `every object and the held one are drawn (${drawn.length})`);
  const half = [0.09, 0.06, 0.03];
  for (let axis = 0; axis < 3; ++axis) {
    const near = (a, b) => Math.abs(a - b) < 1e-5;
    check(near(bowl.min[axis], bowlPosition[axis] - half[axis]) && near(bowl.max[axis], bowlPosition[axis] + half[axis]),
      `the bowl spans ${bowlPosition[axis]} ± ${half[axis]} along axis ${axis} (${bowl.min[axis]}..${bowl.max[axis]})`);
  }
  // The view frames the three paths: the camera orbits the middle of their bounds, every
  // waypoint is in view and they span a good part of its height.
  const paths = await page.evaluate(() => window.coactive.ranking().slice(0, 3).map((id) => window.coactive.state.trajectories.get(id).waypoints.map((w) => w.object.position)));
  const lo = [0, 1, 2].map((a) => Math.min(...paths.flat().map((p) => p[a])));
  const hi = [0, 1, 2].map((a) => Math.max(...paths.flat().map((p) => p[a])));
  const framing = await page.evaluate(() => window.coactive.framing());
  check(framing.target.every((v, a) => Math.abs(v - (lo[a] + hi[a]) / 2) < 1e-6), `the camera orbits the middle of the paths (${framing.target})`);
  check(framing.inside && framing.heightShare > 0.25, `every waypoint of the paths is in view, spanning ${(framing.heightShare * 100).toFixed(0)}% of its height`);
  // Name labels do not cover each other, even zoomed out 4 times, where they crowd together
  // (the arm paused, a few frames later).
  await page.evaluate(() => {
    window.coactive.setPlaying(false);
    window.coactive.zoom(4);
  });
  await page.waitForTimeout(1500);
  const overlaps = await page.evaluate(() => {
    const rects = [...document.querySelectorAll('#view .label')]
      .filter((e) => !/^\d+$/.test(e.textContent) && e.style.display !== 'none')
      .map((e) => ({ text: e.textContent, r: e.getBoundingClientRect() }))
      .filter(({ r }) => r.width > 0);
    const out = [];
    for (let i = 0; i < rects.length; ++i)
      for (let j = i + 1; j < rects.length; ++j) {
        const a = rects[i].r, b = rects[j].r;
        if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1) out.push(`${rects[i].text} / ${rects[j].text}`);
      }
    return { count: rects.length, out };
  });
  check(overlaps.count >= 3 && overlaps.out.length === 0, `no two of the ${overlaps.count} name labels overlap (${overlaps.out.join('; ')})`);
  await page.evaluate(() => {
    window.coactive.zoom(0.25);
    window.coactive.setPlaying(true);
  });
  check(!(await page.locator('#error').isVisible()), 'no error banner on load');

  // A/B playback: the top and the second candidate in turn; selecting a row ends it.
  {
    const [first, second] = await page.evaluate(() => window.coactive.ranking().slice(0, 2));
    await page.locator('#candidates li[data-id] >> nth=1').locator('button.ab').click();
    check((await page.locator('#view-playing').textContent()) === `A/B: playing ${first} (#1), then ${second} (#2)`,
      `A/B starts with the top (${await page.locator('#view-playing').textContent()})`);
    await page.waitForFunction((id) => window.coactive.selected() === id, second, { timeout: 30000 });
    check((await page.locator('#view-playing').textContent()) === `A/B: playing ${second} (#2), then ${first} (#1)`,
      'then plays the second candidate');
    check(await page.locator(`#candidates li[data-id="${second}"]`).evaluate((li) => li.classList.contains('selected')),
      'the row of the candidate playing is marked');
    await page.locator(`#candidates li[data-id="${first}"]`).click();
    check((await page.locator('#view-playing').textContent()) === `Watching ${first} (#1)`, 'selecting a row ends the A/B playback');
  }

  // Accessibility: axe-core finds no violation in the loaded page (WCAG 2 A and AA rules).
  await page.addScriptTag({ path: join(webRoot, 'node_modules', 'axe-core', 'axe.min.js') });
  const audit = await page.evaluate(() => window.axe.run(document, { runOnly: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'best-practice'] }));
  const violations = audit.violations.map((v) => `${v.id} (${v.impact}): ${v.nodes.map((n) => n.target.join(' ')).slice(0, 3).join('; ')}`);
  check(violations.length === 0, `axe-core: no accessibility violations (${violations.join(' | ')})`);
  log(`axe-core ${audit.testEngine.version}: ${audit.passes.length} rules pass, ${audit.incomplete.length} need a person to judge`);
  // A candidate row is reached by keyboard and Enter shows it.
  await page.focus('#candidates li[data-id] >> nth=2');
  await page.keyboard.press('Enter');
  check((await page.evaluate(() => window.coactive.selected())) === before[2], 'Enter on a focused row shows that candidate');

  // Prefer the second candidate: the ranking changes and the re-rank event is stored.
  const second = before[1];
  // Timed in the page: from the click to the new ranking listed.
  const { ranking: reranked, ms: feedbackMs } = await page.evaluate(async (old) => {
    const start = performance.now();
    document.querySelectorAll('#candidates li[data-id]')[1].querySelector('button.prefer').click();
    await new Promise((done) => {
      const poll = () => {
        const now = window.coactive.ranking();
        const listed = [...document.querySelectorAll('#candidates li[data-id]')].map((li) => li.dataset.id).join();
        if (!window.coactive.busy() && now.join() !== old.join() && listed === now.slice(0, 3).join()) done();
        else setTimeout(poll, 5);
      };
      poll();
    });
    return { ranking: window.coactive.ranking(), ms: performance.now() - start };
  }, before);
  log(`timing: feedback to the new ranking listed ${feedbackMs.toFixed(0)} ms (in the page)`);
  log(`after preferring ${second}: top three ${reranked.slice(0, 3).join(', ')}`);
  const shown = await page.locator('#candidates li[data-id]').evaluateAll((items) => items.map((li) => li.dataset.id));
  check(shown.join() === reranked.slice(0, 3).join(), 'the list shows the new ranking');
  check((await page.locator('#count-rerank').textContent()) === '1', 'the panel counts one re-rank feedback');
  let { events } = await getJson(`${url}/api/sessions/${sessionId}/events`);
  check(events.some((e) => e.kind === 'rerank' && e.chosen === second && e.top === before[0]), 'the re-rank event is stored');
  // The panel says what the feedback did: where the preferred candidate went, the top three, and
  // when the robot still proposes another, by how much and why.
  check(await page.locator('#effect').isVisible(), 'the effect of the feedback is shown');
  check((await page.evaluate(() => document.activeElement && document.activeElement.id)) === 'effect',
    'keyboard focus moves to what the feedback did');
  const effect = await page.locator('#effect-text').textContent();
  const nowRank = reranked.indexOf(second) + 1;
  check(effect.includes(`You preferred ${second} (#2); it is now #${nowRank} of`), `the effect names the preferred candidate's move (${effect})`);
  check(effect.includes('Top three') || effect.includes('top three'), `the effect names the top three (${effect})`);
  if (reranked[0] === second) {
    check(effect.includes(`now proposes ${second}`), `the effect says the preferred one is proposed now (${effect})`);
  } else {
    check(effect.includes(`still proposes ${reranked[0]}`), `the effect says which one is still proposed (${effect})`);
    const reasons = await page.locator('#effect-reasons li').allTextContents();
    check(reasons.length >= 1 && reasons.every((r) => r.includes('favours')), `with the model's reasons (${reasons.join(' | ')})`);
  }

  // Drag the waypoint gizmo of the top trajectory and release: a correction is submitted.
  await page.evaluate(() => window.coactive.setPlaying(false));
  const top = reranked[0];
  const n = await page.evaluate((id) => window.coactive.state.trajectories.get(id).waypoints.length, top);
  const index = Math.floor(n / 2);
  const at = await page.evaluate((i) => window.coactive.waypointScreenPosition(i), index);
  log(`dragging waypoint ${index} of ${top} from (${at.x.toFixed(0)}, ${at.y.toFixed(0)})`);
  // Mid-drag, the arm follows the gizmo: it is drawn at the configuration the preview solved.
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + 12, at.y - 18, { steps: 6 });
  const midPreview = await until('a preview of the half-way pose', 20, async () => {
    const { last } = await page.evaluate(() => window.coactive.previews());
    return last && last.index === index ? last : null;
  });
  await page.waitForTimeout(300);
  const { last: drawnPreview } = await page.evaluate(() => window.coactive.previews());
  if (drawnPreview.reachable) {
    const arm = await page.evaluate(() => window.coactive.armJoints());
    check(arm.every((v, j) => Math.abs(v - drawnPreview.q[j]) < 1e-6), `mid-drag the arm is drawn at the previewed configuration (${arm.map((v) => v.toFixed(3)).join(', ')})`);
  }
  check((await page.locator('#gizmo-status').textContent()).startsWith(`Waypoint ${index}:`),
    `the panel says what the correction would do (${await page.locator('#gizmo-status').textContent()})`);
  log(`mid-drag preview: ${JSON.stringify({ reachable: midPreview.reachable, bend: midPreview.bend, changed: midPreview.changed, max_deviation: midPreview.max_deviation })}`);
  await page.mouse.move(at.x + 25, at.y - 35, { steps: 6 });
  await page.mouse.up();
  // A pose the path cannot bend through asks first: send it anyway.
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 20000 });
  if (await page.locator('#detour').isVisible()) {
    log(`asked before a re-plan: ${await page.locator('#detour-text').textContent()}`);
    await page.locator('#detour-send').click();
  }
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
    // The correction is local: 5 or more waypoints from the moved one, the path is as it was.
    const before = await getJson(`${url}/api/sessions/${sessionId}/tasks/0/trajectories/${top}`);
    const after = await getJson(`${url}/api/sessions/${sessionId}/tasks/0/trajectories/${event.chosen}`);
    let far = 0;
    after.waypoints.forEach((w, i) => {
      if (Math.abs(i - event.data.via_index) < 5) return;
      const a = w.tool.position, b = before.waypoints[i].tool.position;
      far = Math.max(far, Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    });
    check(event.data.via_index === index && far < 0.02,
      `the tool is where it was 5 or more waypoints from the moved one (at most ${(far * 100).toFixed(2)} cm away)`);
    check((await page.locator('#gizmo-status').textContent()).includes('of the path changed'), 'the panel says which waypoints changed');
    if (ranking[0] === event.chosen) {
      const at = Number(await page.inputValue('#waypoint-index'));
      check(at === event.data.via_index, `the gizmo moves to the corrected waypoint ${event.data.via_index} of the new top (at ${at})`);
    }
  } else {
    const message = await page.locator('#error-text').textContent();
    check(message.length > 0, 'the error banner names the failure');
    log(`re-plan failure shown: ${message}`);
    await page.locator('#error-close').click();
  }

  // Drag the gizmo far above the table, out of the arm's reach: the previews during the drag say
  // so (the ghost turns red), the correction is not sent, nothing is stored, the banner says why,
  // the gizmo goes back, and the interface goes on.
  const storedBefore = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events;
  const rankingBefore = await page.evaluate(() => window.coactive.ranking());
  const farTop = rankingBefore[0];
  const farN = await page.evaluate((id) => window.coactive.state.trajectories.get(id).waypoints.length, farTop);
  const farIndex = Math.floor(farN / 2);
  const from = await page.evaluate((i) => window.coactive.waypointScreenPosition(i), farIndex);
  let corrections = 0;
  const countCorrections = (r) => {
    if (r.method() === 'POST' && r.url().endsWith('/tasks/0/waypoint')) ++corrections;
  };
  page.on('request', countCorrections);
  const previewsBefore = (await page.evaluate(() => window.coactive.previews())).requests;
  log(`dragging waypoint ${farIndex} of ${farTop} 320 px up from (${from.x.toFixed(0)}, ${from.y.toFixed(0)})`);
  await dragGizmo(page, from, 0, -320);
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 20000 });
  page.off('request', countCorrections);
  const previewed = await page.evaluate(() => window.coactive.previews());
  check(previewed.requests > previewsBefore, `the drag asked for previews (${previewed.requests - previewsBefore})`);
  check(previewed.last && previewed.last.reachable === false && previewed.last.index === farIndex,
    `the last preview says waypoint ${farIndex} is out of reach (${JSON.stringify(previewed.last)})`);
  check(corrections === 0, `the far correction is not sent (${corrections} requests)`);
  check(await page.locator('#error').isVisible(), 'the error banner is shown');
  const bannerText = await page.locator('#error-text').textContent();
  check(bannerText.startsWith('Not sent') && bannerText.includes(previewed.last.reason),
    `the banner says why, in the server's words (${bannerText})`);
  log(`far correction not sent: ${bannerText}`);
  const storedAfter = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events;
  check(storedAfter.length === storedBefore.length, `no event is stored by the far correction (${storedBefore.length} -> ${storedAfter.length})`);
  check((await page.evaluate(() => window.coactive.ranking())).join() === rankingBefore.join(), 'the ranking is unchanged');
  const back = await page.evaluate(() => window.coactive.waypointScreenPosition());
  check(Math.hypot(back.x - from.x, back.y - from.y) < 0.5, `the gizmo is back on the waypoint (${back.x}, ${back.y})`);
  // The server still refuses such a correction sent directly (422, nothing stored).
  const farTool = (await getJson(`${url}/api/sessions/${sessionId}/tasks/0/trajectories/${farTop}`)).waypoints[farIndex].tool;
  farTool.position[2] += 2.0;
  const direct = await fetch(`${url}/api/sessions/${sessionId}/tasks/0/waypoint`, {
    method: 'POST', headers: { Authorization: `Bearer ${TOKEN}`, 'Content-Type': 'application/json' },
    body: JSON.stringify({ trajectory: farTop, index: farIndex, tool: farTool }) });
  check(direct.status === 422, `the server refuses it sent directly (HTTP ${direct.status})`);

  // A drag along an axis nearly parallel to the line of sight (the camera 12 degrees off the
  // gizmo's z axis): 10 px carry the handle at most 2.5 times the width 10 px span at its depth
  // (without the bound, about 1 / sin 12 degrees = 4.8 times). Brought back to where it began,
  // nothing is sent.
  {
    const distance = 0.8, tilt = (12 * Math.PI) / 180;
    const camera = await page.evaluate(([d, a]) => window.coactive.viewGizmoFrom([0, -d * Math.sin(a), d * Math.cos(a)]), [distance, tilt]);
    await page.waitForTimeout(200);
    const start = await page.evaluate(() => window.coactive.gizmoPosition());
    const centre = await page.evaluate((p) => window.coactive.screenOf(p), start);
    const tip = await page.evaluate((p) => window.coactive.screenOf([p[0], p[1], p[2] + 0.08]), start);
    const along = Math.hypot(tip.x - centre.x, tip.y - centre.y);
    const u = [(tip.x - centre.x) / along, (tip.y - centre.y) / along];
    const grab = { x: centre.x + 0.7 * along * u[0], y: centre.y + 0.7 * along * u[1] };
    await page.mouse.move(grab.x, grab.y);
    await page.waitForTimeout(100);
    const axis = await page.evaluate(() => window.coactive.gizmoAxis());
    const sentBefore = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events.length;
    await page.mouse.down();
    await page.mouse.move(grab.x + 10 * u[0], grab.y + 10 * u[1], { steps: 5 });
    const moved = await page.evaluate(() => window.coactive.gizmoPosition());
    await page.mouse.move(grab.x, grab.y, { steps: 5 });
    await page.mouse.up();
    await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 20000 });
    const reach = (2.5 * 10 * 2 * distance * Math.tan((45 * Math.PI) / 360)) / 820;
    const carried = Math.hypot(moved[0] - start[0], moved[1] - start[1], moved[2] - start[2]);
    check(axis === 'Z', `the pointer is on the gizmo's z axis (${axis})`);
    check(carried > 0.5 * reach && carried <= reach * 1.01,
      `10 px along a nearly parallel axis carry the handle ${(carried * 100).toFixed(2)} cm, at most ${(reach * 100).toFixed(2)} cm`);
    const sentAfter = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events.length;
    check(sentAfter === sentBefore, `a drag brought back to where it began sends nothing (${sentAfter - sentBefore} events)`);
    await page.evaluate((c) => window.coactive.setCamera(c), camera);
  }

  // The interface still works: preferring the second candidate re-ranks and clears the banner.
  const reranks = storedAfter.filter((e) => e.kind === 'rerank').length;
  const secondAgain = rankingBefore[1];
  const rerankedAgain = await preferSecond(page, rankingBefore);
  log(`after preferring ${secondAgain}: top three ${rerankedAgain.slice(0, 3).join(', ')}`);
  ({ events } = await getJson(`${url}/api/sessions/${sessionId}/events`));
  check(events.length === storedAfter.length + 1 && events.at(-1).kind === 'rerank' && events.at(-1).chosen === secondAgain,
    'the second re-rank event is stored');
  check((await page.locator('#count-rerank').textContent()) === String(reranks + 1), 'the panel counts the new re-rank feedback');
  check(!(await page.locator('#error').isVisible()), 'the banner is gone after the accepted feedback');

  // A waypoint correction by keyboard: the view focused, Page Up twice (2 cm up) and Enter.
  ({ events } = await getJson(`${url}/api/sessions/${sessionId}/events`));
  const beforeKeys = events.length;
  await page.focus('#view');
  await page.keyboard.press('PageUp');
  await page.keyboard.press('PageUp');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 60000 });
  ({ events } = await getJson(`${url}/api/sessions/${sessionId}/events`));
  const keyed = events.length === beforeKeys + 1 && events.at(-1).kind === 'waypoint';
  const refused = await page.locator('#error').isVisible();
  check(keyed || refused, `the keyboard correction is stored as a waypoint event or its failure shown (${events.length - beforeKeys} new events)`);
  // "About equal": stored as a neither event, the ranking unchanged, the box says so.
  const rankingBeforeNeither = await page.evaluate(() => window.coactive.ranking());
  await page.locator('#neither').click();
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 60000 });
  const afterNeither = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events;
  check(afterNeither.at(-1).kind === 'neither', 'the about-equal answer is stored as a neither event');
  check((await page.evaluate(() => window.coactive.ranking())).join() === rankingBeforeNeither.join(), 'it leaves the ranking');
  check((await page.locator('#effect-text').textContent()).includes('none of the candidates shown is better'),
    'the box says the answer was noted and why the ranking stays');
  await page.locator('#undo').click();
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 60000 });

  // Undo takes the last feedback back without loading the scene or the robot again.
  const loadsBeforeUndo = robotLoads;
  await page.locator('#undo').click();
  await page.waitForFunction(() => !window.coactive.busy(), null, { timeout: 60000 });
  const afterUndo = (await getJson(`${url}/api/sessions/${sessionId}/events`)).events;
  check(afterUndo.at(-1).kind === 'undo', 'undo is stored as an undo event');
  check(robotLoads === loadsBeforeUndo, `undo does not load the robot again (${robotLoads - loadsBeforeUndo} loads)`);
  check(!(await page.locator('#effect').isVisible()), 'undo hides what the undone feedback did');
  check(wholeSets.length === 0, `no request downloads every trajectory of a task (${wholeSets.join(', ')})`);
  if (keyed) {
    check(events.at(-1).data.input === 'tool', 'the keyboard correction sends a tool pose');
    log(`keyboard correction stored as event ${events.at(-1).seq} (${events.at(-1).chosen})`);
  } else {
    log(`keyboard correction refused: ${await page.locator('#error-text').textContent()}`);
  }

  check(pageErrors.length === 0, `no script errors in the page (${pageErrors.join('; ')})`);
  if (screenshot) {
    mkdirSync(dirname(resolve(screenshot)), { recursive: true });
    await page.evaluate(() => window.coactive.setPlaying(true));
    await page.waitForTimeout(1200);
    await page.screenshot({ path: screenshot });
    log(`screenshot saved to ${screenshot}`);
  }

  // Export the model through the page's link (it carries the token) and start a new session
  // from the file: it ranks with the exported weights before any feedback of its own.
  const exportHref = await page.locator('#export-model').getAttribute('href');
  check(exportHref.includes(`/api/sessions/${sessionId}/model/export`) && exportHref.includes(`token=${TOKEN}`),
    `the export link names the session's model and carries the token (${exportHref})`);
  const exportedModel = await page.evaluate(async (href) => (await fetch(href)).json(), exportHref);
  check(exportedModel.format === 'coactive-model' && exportedModel.parameters.w.length === 271,
    'the exported file is a model with one weight per feature');
  const modelFile = join(scratch, 'model.json');
  writeFileSync(modelFile, JSON.stringify(exportedModel));
  await page.locator('#new-session summary').click();
  await page.fill('#new-user', 'e2e-from-model');
  await page.fill('#new-candidates', '6');
  await page.setInputFiles('#new-model', modelFile);
  const createdResponse = page.waitForResponse((r) => r.url().endsWith('/api/sessions') && r.request().method() === 'POST');
  await page.locator('#new-session-form button[type=submit]').click();
  const fromModel = await (await createdResponse).json();
  check(fromModel.started_from_model === true && fromModel.model_version === 0,
    `the new session starts from the model (${JSON.stringify({ started: fromModel.started_from_model, version: fromModel.model_version })})`);
  await page.waitForFunction((id) => window.coactive.state.sessionId === id && !window.coactive.busy(), fromModel.id, { timeout: 60000 });
  const newModel = await getJson(`${url}/api/sessions/${fromModel.id}/model`);
  check(JSON.stringify(newModel.model.parameters.w) === JSON.stringify(exportedModel.parameters.w),
    'its model is the exported one');
  log(`session ${fromModel.id} started from the exported model of ${sessionId}`);
  check(pageErrors.length === 0, `no script errors in the page (${pageErrors.join('; ')})`);

  // A session that learns with the Bayesian learner choosing its questions: the panel names the
  // learner, shows each score's deviation and what comparing a candidate with the top would tell.
  await page.locator('#new-session summary').click();
  await page.fill('#new-user', 'e2e-active');
  await page.fill('#new-candidates', '6');
  await page.setInputFiles('#new-model', []);
  await page.selectOption('#new-learner', 'bayes-active');
  const activeResponse = page.waitForResponse((r) => r.url().endsWith('/api/sessions') && r.request().method() === 'POST');
  await page.locator('#new-session-form button[type=submit]').click();
  const active = await (await activeResponse).json();
  check(active.learner === 'bayes-active', `the new session learns with bayes-active (${active.learner})`);
  await page.waitForFunction((id) => window.coactive.state.sessionId === id && !window.coactive.busy(), active.id, { timeout: 60000 });
  check((await page.locator('#learner-name').textContent()) === 'bayes-active', 'the panel names the learner');
  const rows = await page.locator('#candidates li .score').allTextContents();
  check(rows.length >= 3 && rows.every((text) => text.includes('±')) && !rows[0].includes('bits') && rows.slice(1).every((text) => text.includes('bits')),
    `scores with their deviation, and the information of each question after the top (${rows.join(' | ')})`);
  check(pageErrors.length === 0, `no script errors in the page (${pageErrors.join('; ')})`);

  // The waypoint to correct is kept to the top candidate's interior waypoints, whatever is typed.
  const waypoints = await page.evaluate(() => window.coactive.state.trajectories.get(window.coactive.ranking()[0]).waypoints.length);
  for (const [typed, kept] of [['999', waypoints - 2], ['0', 1], ['-4', 1]]) {
    await page.fill('#waypoint-index', typed);
    await page.locator('#waypoint-index').dispatchEvent('change');
    const value = Number(await page.inputValue('#waypoint-index'));
    check(value === kept, `typing ${typed} as the waypoint to correct keeps ${kept} (got ${value})`);
  }
  check(pageErrors.length === 0, `no script errors after out-of-range waypoints (${pageErrors.join('; ')})`);

  // A phone held upright (390 x 844): the 3-D view keeps more than half the height, the panel
  // below it.
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(300);
  const narrow = await page.evaluate(() => {
    const view = document.getElementById('view').getBoundingClientRect();
    const panel = document.getElementById('panel').getBoundingClientRect();
    const canvas = document.querySelector('#view canvas').getBoundingClientRect();
    return { view: view.height, top: view.top, panelTop: panel.top, canvas: canvas.height };
  });
  check(narrow.view >= 0.5 * 844 && narrow.canvas >= 0.5 * 844 && narrow.panelTop >= narrow.view - 1,
    `at 390 x 844 the 3-D view is ${Math.round(narrow.view)} px high with the panel below it (${JSON.stringify(narrow)})`);
  await page.setViewportSize({ width: 1360, height: 820 });

  // A participant's link: its key opens that session alone, without the session list or the
  // new-session form, and does not reach another session.
  check(typeof created.participant_link === 'string' && created.participant_link.includes(created.participant_key),
    `the creator gets the participant's link (${created.participant_link})`);
  const other = await fetch(`${url}/api/sessions/${fromModel.id}`, { headers: { Authorization: `Bearer ${created.participant_key}` } });
  check(other.status === 403, `the participant's key does not reach another session (HTTP ${other.status})`);
  const participant = await browser.newPage({ viewport: { width: 1360, height: 820 } });
  participant.on('pageerror', (error) => pageErrors.push(error.message));
  await participant.goto(`${url}${created.participant_link}`);
  await participant.waitForFunction(() => window.coactive && window.coactive.ready && window.coactive.ranking().length >= 3, null, { timeout: 60000 });
  check(await participant.evaluate(() => window.coactive.state.sessionId) === created.id, 'the participant page opened its session');
  check(await participant.locator('#session-select').isDisabled(), 'the participant cannot switch sessions');
  check(!(await participant.locator('#new-session').isVisible()), 'the participant sees no new-session form');
  // The study: instructions first; the task's clock starts when the participant presses Start.
  check(await participant.locator('#study-overlay').isVisible() &&
    (await participant.locator('#study-title').textContent()) === 'Welcome' &&
    (await participant.locator('#study-start').textContent()) === 'Start task 1',
    'the participant first sees the instructions and a Start button');
  check(!(await getJson(`${url}/api/sessions/${created.id}/events`)).events.some((e) => e.kind === 'shown'),
    'no display is recorded before Start');
  await participant.addScriptTag({ path: join(webRoot, 'node_modules', 'axe-core', 'axe.min.js') });
  const introAudit = await participant.evaluate(() => window.axe.run(document, { runOnly: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'best-practice'] }));
  const introViolations = introAudit.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical').map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(' ')).slice(0, 4).join('; ')}`);
  check(introViolations.length === 0, `axe-core on the instructions: no serious or critical violations (${introViolations.join(' | ')})`);
  await participant.locator('#study-start').click();
  await participant.waitForFunction(() => !window.coactive.busy() && document.getElementById('study-overlay').hidden, null, { timeout: 20000 });
  const shownEvents = (await getJson(`${url}/api/sessions/${created.id}/events`)).events.filter((e) => e.kind === 'shown');
  const presented = (await getJson(`${url}/api/sessions/${created.id}`)).tasks[0].presented;
  check(shownEvents.length === 1 && presented === shownEvents[0].created,
    `Start records the display and the task's clock starts then (${JSON.stringify({ shown: shownEvents.length, presented })})`);
  // The participant gives feedback; the page does not ask for the session list it may not see.
  const participantBefore = await participant.evaluate(() => window.coactive.ranking());
  const participantAfter = await preferSecond(participant, participantBefore);
  check(participantAfter[0] === participantBefore[1], 'the participant\'s re-rank puts their choice on top');
  check(!(await participant.locator('#error').isVisible()), 'no error banner after the participant\'s feedback');

  // A stale tab: the operator's page still shows the ranking the participant has just changed.
  // Its feedback is refused (409), it says so, and it shows the current ranking instead.
  await page.goto(`${url}/?session=${created.id}&token=${TOKEN}`);
  await page.waitForFunction((id) => window.coactive.ready && window.coactive.state.sessionId === id && !window.coactive.busy(),
    created.id, { timeout: 60000 });
  // The operator's tab goes to the background: a hidden page does not ask for the session's
  // version, so it stays stale while the participant answers.
  const setVisibility = (shown) => page.evaluate((visible) => {
    Object.defineProperty(document, 'visibilityState', { configurable: true, get: () => (visible ? 'visible' : 'hidden') });
    document.dispatchEvent(new Event('visibilitychange'));
  }, shown);
  await setVisibility(false);
  await page.waitForFunction(() => !window.coactive.sync().inFlight, null, { timeout: 20000 });
  const pollsHidden = (await page.evaluate(() => window.coactive.sync())).polls;
  const staleShown = await page.evaluate(() => window.coactive.ranking());
  const eventsBefore = (await getJson(`${url}/api/sessions/${created.id}/events`)).events.length;
  await preferSecond(participant, await participant.evaluate(() => window.coactive.ranking()));
  await new Promise((r) => setTimeout(r, 2500));  // longer than the visible page's interval
  check((await page.evaluate(() => window.coactive.sync())).polls === pollsHidden, 'a hidden page does not poll');
  await page.locator('#candidates li[data-id] >> nth=1').locator('button.prefer').click();
  await page.waitForFunction(() => !window.coactive.busy() && window.coactive.lastError(), null, { timeout: 20000 });
  const staleError = await page.evaluate(() => window.coactive.lastError());
  check(/The ranking changed since this page showed it/.test(staleError), `the stale tab says its ranking changed (${staleError})`);
  const eventsAfter = (await getJson(`${url}/api/sessions/${created.id}/events`)).events.length;
  check(eventsAfter === eventsBefore + 1, `only the participant's feedback is stored (${eventsBefore} -> ${eventsAfter})`);
  const current = (await getJson(`${url}/api/sessions/${created.id}/tasks/0/ranking`)).ranking.map((r) => r.id);
  check(JSON.stringify(await page.evaluate(() => window.coactive.ranking())) === JSON.stringify(current),
    `the stale tab now shows the current ranking (was ${staleShown.slice(0, 3).join(', ')})`);
  // Visible again, the operator's tab follows the participant's next answer on its own.
  await setVisibility(true);
  const updatesBefore = (await page.evaluate(() => window.coactive.sync())).updates;
  await preferSecond(participant, await participant.evaluate(() => window.coactive.ranking()));
  const followed = (await getJson(`${url}/api/sessions/${created.id}/tasks/0/ranking`));
  await page.waitForFunction(({ ids, version }) => !window.coactive.busy() &&
    window.coactive.state.session.model_version === version && window.coactive.ranking().join() === ids,
  { ids: followed.ranking.map((r) => r.id).join(), version: followed.model_version }, { timeout: 20000 });
  const syncText = await page.locator('#sync-status').textContent();
  check(await page.locator('#sync-status').isVisible() && /changed in another tab or window, last a re-rank on task 1/.test(syncText),
    `the operator's tab shows the participant's answer without being asked, and says so (${syncText})`);
  check((await page.evaluate(() => window.coactive.sync())).updates === updatesBefore + 1, 'it reloaded once');
  check((await page.locator('#model-version').textContent()) === String(followed.model_version), 'its panel shows the new model version');
  // The participant is satisfied with the last (only) task: a thank-you page; the study record's
  // time runs from the display; the operator's study view lists the participant.
  await participant.selectOption('#self-score', '5');
  await participant.locator('#satisfied').click();
  await participant.waitForFunction(() => !window.coactive.busy() && !document.getElementById('study-overlay').hidden, null, { timeout: 20000 });
  check((await participant.locator('#study-title').textContent()) === 'Thank you', 'after the last task the participant sees a thank-you page');
  const finalEvents = (await getJson(`${url}/api/sessions/${created.id}/events`)).events;
  const satisfiedEvent = finalEvents.filter((e) => e.kind === 'satisfied').at(-1);
  const record = (await getJson(`${url}/api/study`)).records.find((r) => r.session === created.id);
  check(record && record.self_score === 5 && Math.abs(record.seconds_to_satisfaction - (satisfiedEvent.created - shownEvents[0].created)) < 1e-9,
    `the study record's time counts from Start (${record && record.seconds_to_satisfaction} s)`);
  await page.locator('#study-results summary').click();
  await page.waitForFunction(() => document.querySelector('#study-table table'), null, { timeout: 20000 });
  const studyUsers = await page.locator('#study-table tbody tr td:first-child').allTextContents();
  check(studyUsers.includes('e2e'), `the operator's study view lists the participant (${studyUsers.join(', ')})`);
  check(pageErrors.length === 0, `no script errors in the participant's page (${pageErrors.join('; ')})`);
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
