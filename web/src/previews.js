// Previews of a waypoint correction while the gizmo moves (POST .../waypoint/preview): one
// request at a time, at most 10 a second, the latest pose only; an answer is drawn when it is
// still for the pose the gizmo shows. Used by main.js.

const $ = (id) => document.getElementById(id);
const PREVIEW_INTERVAL_MS = 100;

/// What a preview answer says, in words.
export function previewText(answer) {
  const at = `Waypoint ${answer.index}`;
  if (!answer.reachable) return `${at}: out of reach here (${answer.reason}).`;
  const [first, last] = answer.changed;
  if (!answer.bend)
    return `${at}: reachable, but the path cannot bend through it without a collision: when sent, the robot ` +
      `re-plans waypoints ${first} to ${last}, which may take a detour.`;
  return `${at}: reachable. The path bends over waypoints ${first} to ${last} (the tool moves up to ` +
    `${(answer.max_deviation * 100).toFixed(1)} cm); the rest stays as it is. Let go or press Enter to send.`;
}

/// The previews of one page: `request(correction)` as the gizmo moves, `previewFor(correction)`
/// for the answer to exactly that correction, `stats()` for the test hook.
export function createPreviews({ state, api, view }) {
  const preview = { inFlight: null, pending: null, last: null, lastKey: null, requests: 0 };

  function fetchPreview(correction) {
    const key = JSON.stringify(correction);
    ++preview.requests;
    const started = performance.now();
    const promise = api.previewWaypoint(state.sessionId, state.task, correction).then((answer) => {
      preview.last = answer;
      preview.lastKey = key;
      if (JSON.stringify(view.gizmoCorrection()) === key) {
        view.showPreview(answer);
        $('gizmo-status').textContent = previewText(answer);
      }
      return answer;
    });
    preview.inFlight = promise
      .catch((error) => {
        $('gizmo-status').textContent = `No preview: ${error.message}`;
      })
      .finally(() => {
        preview.inFlight = null;
        if (preview.pending) setTimeout(pump, Math.max(0, PREVIEW_INTERVAL_MS - (performance.now() - started)));
      });
    return promise;
  }

  function pump() {
    if (preview.inFlight || !preview.pending) return;
    const correction = preview.pending;
    preview.pending = null;
    fetchPreview(correction);
  }

  return {
    /// `correction` null: the gizmo is back on its waypoint (nothing to ask; the line cleared).
    request(correction) {
      preview.pending = correction;
      if (!correction) $('gizmo-status').textContent = '';
      $('detour').hidden = true;
      if (!preview.inFlight) pump();
    },
    /// The preview of exactly this correction (waiting for the one in flight, asking when needed).
    async previewFor(correction) {
      preview.pending = null;
      while (preview.inFlight) await preview.inFlight;
      if (preview.lastKey === JSON.stringify(correction)) return preview.last;
      return fetchPreview(correction);
    },
    stats: () => ({ requests: preview.requests, last: preview.last }),
  };
}
