// Keeps a page in step with its session when another tab, window or person (an operator, a
// second server behind the same balancer) changes it. While the page is visible it asks the
// server every few seconds for the session's version (GET /api/sessions/{id}/version, a few
// bytes); when the session has moved on, it reloads what the page shows and says so. A hidden
// page does not ask; it asks at once when shown again. Used by main.js.

const POLL_INTERVAL_MS = 2000;

const EVENT_WORDS = {
  rerank: 'a re-rank',
  waypoint: 'a waypoint correction',
  neither: 'an “about equal” answer',
  satisfied: 'a task marked satisfied',
  undo: 'an undo',
  shown: 'a task shown to its participant',
};

/// What changed, in words, from the version answer.
export function changeText(version, added) {
  const last = version.last_event;
  const what = last ? `${EVENT_WORDS[last.kind] || last.kind} on task ${last.task + 1}` : 'its events were taken back';
  const count = added > 1 ? ` (${added} answers)` : '';
  const at = new Date().toLocaleTimeString();
  return `Updated at ${at}: this session changed in another tab or window${count}, last ${what}. ` +
    'What you see is the current ranking.';
}

/// The page's watch on its session. `idle()` says whether the page may be redrawn now (no
/// request, drag or question pending); `onChange(version, added)` reloads it. Errors go to
/// `onError` once per run of failures, not every few seconds.
export function createSync({ state, api, idle, onChange, onError }) {
  const stats = { polls: 0, updates: 0, inFlight: false };
  let failing = false;

  async function check() {
    if (stats.inFlight || !state.sessionId || !state.session || document.visibilityState !== 'visible') return;
    const id = state.sessionId;
    const epoch = state.epoch;
    stats.inFlight = true;
    ++stats.polls;
    try {
      const version = await api.version(id);
      failing = false;
      // The page wrote or switched sessions meanwhile: this answer may not know of it.
      if (id !== state.sessionId || epoch !== state.epoch || !state.session) return;
      const added = version.events - state.session.events;
      if (added === 0 && version.model_version === state.session.model_version) return;
      if (!idle()) return;  // asked again at the next tick
      ++stats.updates;
      await onChange(version, Math.abs(added));
    } catch (error) {
      if (!failing) onError(error);
      failing = true;
    } finally {
      stats.inFlight = false;
    }
  }

  setInterval(check, POLL_INTERVAL_MS);
  document.addEventListener('visibilitychange', () => {
    if (document.visibilityState === 'visible') check();
  });
  return { check, stats: () => ({ ...stats }) };
}
