// The coactive teaching interface: pick or create a session, look at the top three candidate
// trajectories of its current task, and improve on the top one by preferring another or by
// dragging one of its waypoints. Every answer of the server updates the ranking at once.
import { api, ApiError, withToken } from './api.js';
import { View, RANK_COLOURS, RANK_PATTERNS, attributeColour } from './view.js';
import { createPreviews, previewText } from './previews.js';
import { participantStep as studyStep, renderStudy } from './study.js';
import { hideEffect, showEffect } from './effect.js';
import { renderCandidateList } from './candidates.js';
import { changeText, createSync } from './sync.js';
import { consoleHooks } from './hooks.js';

const $ = (id) => document.getElementById(id);
const TOP = 3;

const state = {
  sessionId: null,
  session: null,
  task: null, // index of the task shown
  taskDoc: null, // GET .../tasks/{t}: summary, scene_json, joint_names, locked_joints, base_pose
  trajectories: new Map(), // id -> trajectory
  ranking: [],
  taskStart: null, // seconds since the epoch
  busy: false,
  lastError: null,
  participant: false, // opened at a participant's link: this session only
  detour: null, // a correction waiting for 'Send anyway'
  shownTask: null, // "session/task" whose scene and robot are loaded
  epoch: 0, // counts the page's own requests begun and ended (sync.js ignores answers across them)
};

// The session list is asked for before the 3-D view is set up (creating a WebGL context and
// compiling its shaders takes a while in a software renderer), so the two overlap.
let earlySessions = api.sessions();
earlySessions.catch(() => {});  // its error is handled where it is awaited

const view = new View($('view'), {
  fetchBytes: api.bytes,
  urlModifier: withToken,
  onError: (error) => showError(error),
  onCorrection: (correction) => submitCorrection(correction),
  onPreview: (correction) => previews.request(correction),
  onSelect: (id, alternate) => showSelection(id, alternate),
  onPick: (candidate, index) => {
    if (candidate === topId() && index > 0 && index < waypointCount() - 1) {
      $('waypoint-index').value = index;
      placeGizmo();
    } else {
      selectCandidate(candidate);
    }
  },
});

const previews = createPreviews({ state, api, view });

// The legend in the 3-D view: the three paths by colour and pattern, the goal, the gizmo.
(function renderViewLegend() {
  const items = [
    ...['1: the robot\'s proposal', '2', '3'].map((text, i) => ({ text, style: `border-top: 3px ${RANK_PATTERNS[i]} ${RANK_COLOURS[i]}` })),
    { text: 'goal of the held object', style: 'border: 2px solid #2e7d32; height: 8px' },
    { text: 'the held object at the waypoint to correct (red: out of reach)', style: 'background: #ff6f00; height: 10px; opacity: 0.7' },
  ];
  $('view-legend-list').replaceChildren(...items.map(({ text, style }) => {
    const li = document.createElement('li');
    const mark = document.createElement('span');
    mark.className = 'mark';
    mark.style.cssText = style;
    li.append(mark, document.createTextNode(text));
    return li;
  }));
})();

// ---------------------------------------------------------------------------------------------
// Feedback on errors and long requests.

function showError(error) {
  state.lastError = error.message;
  $('error-text').textContent = error instanceof ApiError && error.status ? `${error.message} (HTTP ${error.status})` : error.message;
  $('error').hidden = false;
  console.error(error);
}

function clearError() {
  $('error').hidden = true;
  state.lastError = null;
}

$('error-close').addEventListener('click', clearError);

/// Runs `work` with the spinner shown and the feedback buttons disabled; errors go to the banner.
async function busy(text, work) {
  if (state.busy) return undefined;
  state.busy = true;
  ++state.epoch;
  $('sync-status').hidden = true;
  $('busy-text').textContent = text;
  $('busy').hidden = false;
  document.body.classList.add('busy');
  setButtonsEnabled(false);
  try {
    return await work();
  } catch (error) {
    showError(error);
    return undefined;
  } finally {
    state.busy = false;
    ++state.epoch;
    $('busy').hidden = true;
    document.body.classList.remove('busy');
    setButtonsEnabled(true);
  }
}

function setButtonsEnabled(enabled) {
  const open = state.taskDoc && state.taskDoc.status === 'current';
  for (const button of document.querySelectorAll('#candidates button.prefer')) button.disabled = !enabled || !open;
  $('satisfied').disabled = !enabled || !open;
  $('neither').disabled = !enabled || !open;
  $('undo').disabled = !enabled || !(state.session && state.session.can_undo);
}

// ---------------------------------------------------------------------------------------------
// Sessions.

async function loadSessions() {
  const pending = earlySessions || api.sessions();
  earlySessions = null;
  const { sessions } = await pending;
  const select = $('session-select');
  select.innerHTML = '';
  for (const s of sessions) {
    const option = document.createElement('option');
    option.value = s.id;
    if (s.unavailable) {
      // Kept by the server but not restored at its start (api.md): shown, not selectable.
      option.textContent = `${s.id}: ${s.user}, unavailable (${s.unavailable})`;
      option.disabled = true;
    } else {
      option.textContent = `${s.id}: ${s.user}, task ${Math.min(s.current_task + 1, s.tasks)} of ${s.tasks}${s.complete ? ' (done)' : ''}, ${s.events} events`;
    }
    select.appendChild(option);
  }
  return sessions;
}

async function loadScenes() {
  const { scenes, suites } = await api.scenes();
  const select = $('new-task');
  select.innerHTML = '';
  const group = (name) => {
    const g = document.createElement('optgroup');
    g.label = name;
    select.appendChild(g);
    return g;
  };
  const builtin = group('Built-in scenes');
  for (const scene of scenes) {
    const option = new Option(scene, JSON.stringify(scene));
    builtin.appendChild(option);
  }
  for (const suite of suites) {
    const g = group(`Suite ${suite.name} (${suite.robot})`);
    for (const task of suite.tasks) g.appendChild(new Option(`${task.id}: ${task.activity}`, JSON.stringify({ suite: suite.name, task: task.id })));
  }
}

$('session-select').addEventListener('change', () => openSession($('session-select').value));

$('new-session-form').addEventListener('submit', (event) => {
  event.preventDefault();
  busy('Sampling candidate trajectories…', async () => {
    const request = {
      user: $('new-user').value.trim() || 'guest',
      candidates: Number($('new-candidates').value) || 30,
      tasks: [JSON.parse($('new-task').value)],
    };
    const file = $('new-model').files[0];
    if (!file) request.learner = $('new-learner').value;
    if (file) {
      try {
        request.model = JSON.parse(await file.text());
      } catch (error) {
        throw new Error(`${file.name} is not a model file (not JSON: ${error.message})`);
      }
    }
    const created = await api.createSession(request);
    await loadSessions();
    $('new-session').open = false;
    await openSessionNow(created.id);
  });
});

function openSession(id) {
  return busy('Loading…', () => openSessionNow(id));
}

async function openSessionNow(id) {
  clearError();
  hideEffect();
  state.sessionId = id;
  $('session-select').value = id;
  $('export-model').href = withToken(`/api/sessions/${encodeURIComponent(id)}/model/export`);
  const url = new URL(window.location.href);
  url.searchParams.set('session', id);
  window.history.replaceState(null, '', url);
  state.trajectories.clear();
  state.task = null;
  state.shownTask = null;  // the scene and robot of the session opened, loaded afresh
  await refresh();
}

// ---------------------------------------------------------------------------------------------
// The task and its candidates.

/// Reloads the session and its current task (or its last task once every task is done).
/// Shows the session's current task. Only the trajectories drawn (the top three) are fetched,
/// each once (a trajectory's id never names another within a task); the scene and the robot
/// are loaded again only when the task shown changes, not after an undo or a conflict.
async function refresh() {
  const id = state.sessionId;
  state.session = await api.session(id);
  const tasks = state.session.tasks;
  const t = state.session.complete ? tasks.length - 1 : state.session.current_task;
  const shown = `${id}/${t}`;
  const sameTask = state.shownTask === shown;
  if (!sameTask) {
    state.trajectories.clear();
    $('waypoint-index').value = '';
  }
  state.task = t;
  const doc = await api.task(id, t, false);
  state.taskDoc = doc;
  state.taskStart = tasks[t].presented;
  if (!sameTask) {
    view.setScene(doc.scene_json, doc.scene_meshes);
    renderLegend(doc.scene_json);
  }
  renderTask();
  // The top trajectories download while the robot loads.
  const trajectories = fetchTrajectories(doc.ranking.slice(0, TOP));
  trajectories.catch(() => {});  // awaited below
  if (!sameTask) await view.loadRobot(api.robotUrl(id, t), api.meshBase(id), doc.locked_joints, doc.base_pose);
  await trajectories;
  state.shownTask = shown;
  await applyRanking(doc.ranking);
  if (state.participant) studyStep({ state, api, busy });
}

function renderTask() {
  const doc = state.taskDoc;
  const scene = doc.scene_json;
  const total = state.session.tasks.length;
  $('task-title').textContent = `Task ${state.task + 1} of ${total}: ${scene.name}`;
  $('task-description').textContent = scene.description || `Move the ${scene.manipulated.name} to its goal (green outline).`;
  $('count-rerank').textContent = doc.rerank_feedbacks;
  $('count-waypoint').textContent = doc.waypoint_feedbacks;
  $('model-version').textContent = state.session.model_version;
  $('learner-name').textContent = state.session.learner || 'tpp';
  let done = document.getElementById('complete');
  if (state.session.complete) {
    if (!done) {
      done = document.createElement('p');
      done.id = 'complete';
      done.className = 'complete';
      $('task').appendChild(done);
    }
    done.textContent = `Every task of this session is done (self score ${doc.self_score}). Undo reopens the last one.`;
  } else if (done) {
    done.remove();
  }
}

function renderLegend(scene) {
  const names = new Set();
  for (const object of [...(scene.objects || []), scene.manipulated]) for (const a of object.attributes || []) names.add(a);
  $('legend').innerHTML = '';
  for (const name of names) {
    const li = document.createElement('li');
    li.innerHTML = `<span class="swatch"></span>${name}`;
    li.firstChild.style.background = attributeColour(name);
    $('legend').appendChild(li);
  }
  if (!names.size) $('legend').innerHTML = '<li>none in this scene</li>';
}

const topId = () => (state.ranking[0] ? state.ranking[0].id : null);
const waypointCount = () => (topId() ? state.trajectories.get(topId()).waypoints.length : 0);

/// Fetches the trajectories of these ranking entries not yet known, all at once.
async function fetchTrajectories(entries) {
  const missing = entries.filter((entry) => !state.trajectories.has(entry.id));
  const fetched = await Promise.all(missing.map((entry) => api.trajectory(state.sessionId, state.task, entry.id)));
  missing.forEach((entry, i) => state.trajectories.set(entry.id, fetched[i]));
}

/// Shows a new ranking: fetches the top candidates not yet known, redraws list and paths.
async function applyRanking(ranking) {
  state.ranking = ranking;
  const top = ranking.slice(0, TOP);
  await fetchTrajectories(top);
  view.setCandidates(
    top.map((entry) => ({ id: entry.id, trajectory: state.trajectories.get(entry.id) })),
    state.taskDoc.joint_names,
  );
  renderCandidates();
  const n = waypointCount();
  const input = $('waypoint-index');
  input.max = Math.max(1, n - 2);
  if (!Number(input.value) || Number(input.value) > n - 2 || Number(input.value) < 1) input.value = Math.floor(n / 2);
  placeGizmo();
  setButtonsEnabled(!state.busy);
}

function renderCandidates() {
  renderCandidateList(state, view.selected, {
    prefer: (id) => submitRerank(id),
    show: (id) => selectCandidate(id),
    alternate: (a, b) => {
      view.playAlternately(a, b);
      $('play').textContent = 'Pause';
    },
  });
}

function selectCandidate(id) {
  view.select(id);
}

/// The candidate the arm plays, marked in the list and said in the view (with the A/B pair).
function showSelection(id, alternate) {
  for (const li of document.querySelectorAll('#candidates li')) li.classList.toggle('selected', li.dataset.id === id);
  const rankOf = (c) => state.ranking.findIndex((entry) => entry.id === c) + 1;
  const name = (c) => `${c} (#${rankOf(c)})`;
  $('view-playing').textContent = !id ? '' : alternate
    ? `A/B: playing ${name(id)}, then ${name(alternate[0] === id ? alternate[1] : alternate[0])}`
    : `Watching ${name(id)}`;
}

/// The waypoint to correct as the input gives it, kept to the interior waypoints (1..n-2) of
/// the top candidate: a value typed beyond them (or not a whole number) is replaced by the
/// nearest one.
function waypointToCorrect() {
  const input = $('waypoint-index');
  const last = Math.max(1, waypointCount() - 2);
  let index = Math.round(Number(input.value));
  if (!Number.isFinite(index)) index = Math.floor(waypointCount() / 2);
  index = Math.min(last, Math.max(1, index));
  if (String(index) !== input.value) input.value = index;
  return index;
}

function placeGizmo() {
  $('gizmo-status').textContent = '';
  $('detour').hidden = true;
  const open = state.taskDoc && state.taskDoc.status === 'current';
  view.setGizmo(open ? topId() : null, waypointToCorrect());
}

$('waypoint-index').addEventListener('change', placeGizmo);
$('play').addEventListener('click', () => {
  view.setPlaying(!view.playing);
  $('play').textContent = view.playing ? 'Pause' : 'Play';
});
// The gizmo by keyboard, while the 3-D view has focus: arrows move it along x and y, Page Up and
// Page Down along z (1 cm, 5 mm with Shift), Enter sends the correction, Escape puts it back.
$('view').addEventListener('keydown', (event) => {
  const step = event.shiftKey ? 0.005 : 0.01;
  const moves = { ArrowRight: [step, 0, 0], ArrowLeft: [-step, 0, 0], ArrowUp: [0, step, 0], ArrowDown: [0, -step, 0],
    PageUp: [0, 0, step], PageDown: [0, 0, -step] };
  if (state.busy) return;
  if (moves[event.key]) {
    if (view.nudgeGizmo(...moves[event.key])) event.preventDefault();
  } else if (event.key === 'Enter') {
    event.preventDefault();
    view.releaseGizmo();
  } else if (event.key === 'Escape') {
    view.resetGizmo();
  }
});
window.addEventListener('keydown', (event) => {
  if (event.target.tagName === 'INPUT') return;
  if (event.key === 'r') view.setGizmoMode('rotate');
  if (event.key === 't') view.setGizmoMode('translate');
});

// ---------------------------------------------------------------------------------------------
// Feedback.

/// The list of sessions, again (a participant's page has none: its key reaches its session only).
async function refreshSessionList() {
  if (state.participant) return;
  await loadSessions();
  $('session-select').value = state.sessionId;
}

/// Runs a feedback request; when the ranking it answered has moved on (409 from another tab's
/// feedback), shows the current ranking and says so instead.
async function sendFeedback(send) {
  try {
    return await send();
  } catch (error) {
    if (error instanceof ApiError && error.status === 409 && error.field === 'model_version') {
      await refreshSessionList();
      await refresh();
      throw new ApiError(409, 'The ranking changed since this page showed it (feedback from another tab or window). ' +
        'This is the current ranking: give your feedback again if it still holds.', 'model_version');
    }
    throw error;
  }
}

async function afterFeedback(answer, preferred) {
  clearError();
  const before = state.ranking;
  await refreshSessionList();
  state.session = await api.session(state.sessionId);
  Object.assign(state.taskDoc, await api.task(state.sessionId, state.task, false));
  renderTask();
  await applyRanking(answer.ranking);
  await showEffect({ state, api }, before, answer.ranking, preferred);
}

function submitRerank(chosen) {
  return busy('Re-ranking…', async () => {
    const answer = await sendFeedback(() => api.rerank(state.sessionId, state.task, chosen, state.session.model_version));
    await afterFeedback(answer, chosen);
  });
}

/// A correction checked first: a pose out of reach is not sent (the reason is shown and the
/// gizmo goes back); one the path cannot bend through asks before the robot re-plans.
function submitCorrection(correction) {
  return busy('Checking the corrected pose…', async () => {
    let answer = null;
    try {
      answer = await previews.previewFor(correction);
    } catch {
      // The preview is advice: without it the server still checks the correction.
    }
    if (answer && !answer.reachable) {
      view.resetGizmo();
      throw new Error(`Not sent: waypoint ${answer.index} cannot go there (${answer.reason}).`);
    }
    if (answer && !answer.bend) {
      state.detour = correction;
      $('detour-text').textContent = previewText(answer);
      $('detour').hidden = false;
      $('detour-send').focus();
      return;
    }
    await sendCorrection(correction);
  });
}

$('detour-send').addEventListener('click', () => {
  const correction = state.detour;
  $('detour').hidden = true;
  state.detour = null;
  if (correction) busy('Re-planning near the corrected waypoint…', () => sendCorrection(correction));
});
$('detour-reset').addEventListener('click', () => {
  $('detour').hidden = true;
  state.detour = null;
  view.resetGizmo();
  $('gizmo-status').textContent = '';
});

async function sendCorrection(correction) {
  $('busy-text').textContent = 'Correcting the path near the waypoint…';
  try {
    const answer = await sendFeedback(() =>
      api.waypoint(state.sessionId, state.task, correction, state.session.model_version));
    state.trajectories.set(answer.trajectory.id, answer.trajectory);
    await afterFeedback(answer, answer.trajectory.id);
    // The gizmo goes to the corrected point of the new trajectory when it is the top (the
    // server says at which waypoint the corrected configuration lies), not to the old index.
    if (topId() === answer.trajectory.id && answer.via_index >= 1 && answer.via_index <= waypointCount() - 2) {
      $('waypoint-index').value = answer.via_index;
      placeGizmo();
    }
    $('gizmo-status').textContent = `${answer.trajectory.id}: waypoints ${answer.changed[0]} to ${answer.changed[1]} ` +
      `of ${(answer.trajectory.diversity || {}).corrected_from || 'the path'} changed; the rest is as it was.`;
  } catch (error) {
    view.resetGizmo();
    throw error;
  }
}

$('neither').addEventListener('click', () =>
  busy('Saving…', async () => {
    const answer = await sendFeedback(() => api.neither(state.sessionId, state.task, state.session.model_version));
    clearError();
    state.session = await api.session(state.sessionId);
    renderTask();
    setButtonsEnabled(true);
    $('effect-reasons').innerHTML = '';
    $('effect-text').textContent = `Noted: none of the candidates shown is better than ${answer.ranking[0].id} ` +
      `(${answer.neither_answers} such answer${answer.neither_answers === 1 ? '' : 's'} on this task). The robot keeps ` +
      'its model: it learns from an improvement, so correct a waypoint of the top, prefer a candidate further down, or ' +
      'mark the task satisfied.';
    $('effect').hidden = false;
    $('effect').focus();
  }),
);

$('satisfied').addEventListener('click', () =>
  busy('Saving…', async () => {
    await sendFeedback(() =>
      api.satisfied(state.sessionId, state.task, Number($('self-score').value), state.session.model_version));
    clearError();
    hideEffect();
    await refreshSessionList();
    await refresh();
    if ($('study-results').open) await renderStudy(api);
  }),
);

$('study-csv').href = withToken('/api/study.csv');
$('study-results').addEventListener('toggle', () => {
  if ($('study-results').open) renderStudy(api).catch(showError);
});

$('undo').addEventListener('click', () =>
  busy('Undoing…', async () => {
    await api.undo(state.sessionId);
    clearError();
    hideEffect();
    await refreshSessionList();
    await refresh();
  }),
);

// Another tab, window or person changed the session: show it as it is now, and say so.
const sync = createSync({
  state,
  api,
  idle: () => !state.busy && !state.detour && !view.gizmo.dragging && !view.gizmoCorrection(),
  onChange: (version, added) =>
    busy('Updating…', async () => {
      hideEffect();
      await refreshSessionList();
      await refresh();
      $('sync-status').textContent = changeText(version, added);
      $('sync-status').hidden = false;
    }),
  onError: (error) => showError(error),
});

setInterval(() => {
  if (state.taskStart === null) return;
  const seconds = Math.max(0, Math.floor(Date.now() / 1000 - state.taskStart));
  $('elapsed').textContent = `${Math.floor(seconds / 60)}:${String(seconds % 60).padStart(2, '0')}`;
}, 500);

// ---------------------------------------------------------------------------------------------
// A small hook for the browser test and for scripting the interface from the console (hooks.js).
window.coactive = consoleHooks({ state, view, sync, previews, placeGizmo });

/// A participant's link (`/?session=ID&token=KEY`, docs/api.md): the key reaches that session
/// only, so the page shows it alone, without the list of sessions or a way to create one.
async function startParticipant(id) {
  state.participant = true;
  document.body.classList.add('participant');
  const select = $('session-select');
  select.innerHTML = '';
  const option = document.createElement('option');
  option.value = id;
  option.textContent = id;
  select.appendChild(option);
  select.disabled = true;
  $('new-session').hidden = true;
  await openSessionNow(id);
}

async function start() {
  try {
    const wanted = new URL(window.location.href).searchParams.get('session');
    let listed;
    try {
      // The scenes fill the new-session form only: they do not hold up the first view.
      loadScenes().catch((error) => {
        if (!(error instanceof ApiError && error.status === 403)) showError(error);
      });
      listed = await loadSessions();
    } catch (error) {
      if (!(error instanceof ApiError && error.status === 403 && wanted)) throw error;
      await startParticipant(wanted);
      window.coactive.ready = true;
      return;
    }
    const sessions = listed.filter((s) => !s.unavailable);
    const chosen = sessions.find((s) => s.id === wanted) || [...sessions].reverse().find((s) => !s.complete) || sessions.at(-1);
    if (chosen) await openSessionNow(chosen.id);
    else {
      $('task-title').textContent = 'No session yet';
      $('task-description').textContent = 'Create one with “New session”.';
      $('new-session').open = true;
    }
    window.coactive.ready = true;
  } catch (error) {
    showError(error);
  } finally {
    view.startDrawing();
  }
}

start();
