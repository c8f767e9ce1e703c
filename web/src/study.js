// A participant's study in the page: instructions before the first task, the next task's
// description before each other, its clock started by "Start" (POST .../shown, so loading the
// page is not counted), and a thank-you page after the last. Only a participant's page starts
// the clock: an operator looking at the session does not. And the operator's view of the study
// table. Used by main.js.

const $ = (id) => document.getElementById(id);

function showOverlay(title, paragraphs, button, onPress) {
  $('study-title').textContent = title;
  $('study-text').replaceChildren(...paragraphs.map((text) => {
    const p = document.createElement('p');
    p.textContent = text;
    return p;
  }));
  $('study-start').textContent = button;
  $('study-start').onclick = onPress;
  $('study-overlay').hidden = false;
  // A modal page: what is behind it is out of reach (keyboard, pointer and screen readers).
  for (const behind of [$('panel'), $('view')]) {
    behind.inert = true;
    behind.setAttribute('aria-hidden', 'true');
  }
  $('study-start').focus();
}

function hideOverlay() {
  $('study-overlay').hidden = true;
  for (const behind of [$('panel'), $('view')]) {
    behind.inert = false;
    behind.removeAttribute('aria-hidden');
  }
}

/// The participant's page for the session's state: the overlay its next step needs, or none.
/// `busy(text, work)` runs the Start request as the page runs every request.
export function participantStep({ state, api, busy }) {
  if (!state.participant) return;
  const session = state.session;
  const total = session.tasks.length;
  const tasksText = `${total} task${total === 1 ? '' : 's'}`;
  if (session.complete) {
    showOverlay('Thank you', [
      `You have finished all ${tasksText}. Your answers are saved; you can close this page.`,
    ], 'Look at my last task again', () => {
      hideOverlay();
      $('view').focus();
    });
    return;
  }
  const t = session.current_task;
  if (session.tasks[t].shown) {
    hideOverlay();
    return;
  }
  const scene = state.taskDoc.scene_json;
  const description = scene.description || `Move the ${scene.manipulated.name} to its goal (green outline).`;
  const started = session.tasks.some((task) => task.shown || task.status === 'satisfied');
  const paragraphs = started
    ? [description, 'The time of this task counts from when you press Start.']
    : [
      `You will teach a robot arm how you like objects to be moved, in ${tasksText}. In each, the robot shows ` +
        'its three best trajectories: 1 (black, solid) is what it proposes, 2 (blue, dashed) and 3 (green, dotted) the next.',
      'Improve on its proposal: press “Prefer this” on a trajectory you like better, or drag the orange gizmo to ' +
        'move one waypoint of the proposal (with the 3-D view focused, the arrow keys and Page Up/Down move it too). ' +
        'The robot learns from each answer and proposes again.',
      'When you are happy with its proposal, say how good it is (1 very bad to 5 very good) and press Satisfied. ' +
        'The time of each task counts from when you press Start.',
      `Task 1: ${description}`,
    ];
  showOverlay(started ? `Task ${t + 1} of ${total}` : 'Welcome', paragraphs, `Start task ${t + 1}`, () =>
    busy('Starting…', async () => {
      const answer = await api.shown(state.sessionId, t);
      state.taskStart = answer.presented;
      state.session = await api.session(state.sessionId);
      hideOverlay();
      $('view').focus();
    }));
}

/// The operator's view of the study: the paper's table per user (GET /api/study).
export async function renderStudy(api) {
  const { users, records } = await api.study();
  const table = document.createElement('table');
  const head = table.createTHead().insertRow();
  for (const name of ['user', 'tasks', 're-ranks', 'waypoints', 'minutes', 'self score', 'cross score']) {
    const th = document.createElement('th');
    th.scope = 'col';
    th.textContent = name;
    head.appendChild(th);
  }
  const body = table.createTBody();
  const cell = (stat, digits = 1) => (stat.n ? `${stat.mean.toFixed(digits)} ± ${stat.sd.toFixed(digits)}` : '-');
  for (const u of users) {
    const row = body.insertRow();
    for (const text of [u.user, String(u.tasks), cell(u.rerank_feedbacks), cell(u.waypoint_feedbacks),
      cell(u.minutes_to_satisfaction, 2), cell(u.self_score), cell(u.cross_score)]) row.insertCell().textContent = text;
  }
  $('study-table').replaceChildren(users.length ? table : document.createTextNode('No task is satisfied yet.'));
  $('study-table').dataset.records = String(records.length);
}
