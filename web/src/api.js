// The server's JSON API (docs/api.md). Every failure becomes an ApiError carrying the
// server's status and message, so the interface can show it.

export class ApiError extends Error {
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field;
  }
}

// The server's access token, when it has one (`coactive serve --token`): given once in the
// page's address (?token=...), kept for the tab in sessionStorage and taken out of the address
// bar, then sent with every request.
const TOKEN_KEY = 'coactive-token';
const token = (() => {
  const address = new URL(window.location.href);
  const given = address.searchParams.get('token');
  if (given) {
    try {
      window.sessionStorage.setItem(TOKEN_KEY, given);
    } catch {
      // Storage refused (private mode): the token lives as long as the page.
    }
    address.searchParams.delete('token');
    window.history.replaceState(null, '', address.toString());
    return given;
  }
  try {
    return window.sessionStorage.getItem(TOKEN_KEY);
  } catch {
    return null;
  }
})();

/// `url` with the access token as a query parameter when it is an API address and the server
/// has a token: for what the page loads by URL rather than by request(), the robot's URDF and
/// its meshes.
export function withToken(url) {
  if (!token) return url;
  const resolved = new URL(url, window.location.href);
  if (resolved.origin !== window.location.origin || !resolved.pathname.startsWith('/api')) return url;
  resolved.searchParams.set('token', token);
  return resolved.toString();
}

/// Sends a request; resolves with the JSON answer, or with its bytes (an ArrayBuffer) when
/// `binary` is set. An error answer is thrown as an ApiError with the server's message.
async function request(method, path, body, binary = false) {
  const init = { method, headers: {} };
  if (token) init.headers.Authorization = `Bearer ${token}`;
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (error) {
    throw new ApiError(0, `the server cannot be reached (${error.message})`);
  }
  if (binary && response.ok) return response.arrayBuffer();
  const text = await response.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = null;
  }
  if (!response.ok) {
    const error = data && data.error ? data.error : {};
    throw new ApiError(response.status, error.message || `${method} ${path}: HTTP ${response.status}`, error.field);
  }
  return data;
}

const session = (id) => `/api/sessions/${encodeURIComponent(id)}`;
const task = (id, t) => `${session(id)}/tasks/${t}`;

export const api = {
  sessions: () => request('GET', '/api/sessions'),
  scenes: () => request('GET', '/api/scenes'),
  createSession: (body) => request('POST', '/api/sessions', body),
  session: (id) => request('GET', session(id)),
  /// A few bytes that change whenever the session does (its event count and last event).
  version: (id) => request('GET', `${session(id)}/version`),
  events: (id) => request('GET', `${session(id)}/events`),
  task: (id, t, withTrajectories) => request('GET', task(id, t) + (withTrajectories ? '?trajectories=1' : '')),
  trajectory: (id, t, trajectory) => request('GET', `${task(id, t)}/trajectories/${encodeURIComponent(trajectory)}`),
  /// Feedback says which model version its ranking came from: a ranking that moved on since
  /// (another tab) is answered 409 with the current one.
  rerank: (id, t, chosen, modelVersion) => request('POST', `${task(id, t)}/rerank`, { chosen, model_version: modelVersion }),
  waypoint: (id, t, body, modelVersion) => request('POST', `${task(id, t)}/waypoint`, { ...body, model_version: modelVersion }),
  /// What a correction would do (the arm's configuration, the bent path, or why not); stores nothing.
  previewWaypoint: (id, t, body) => request('POST', `${task(id, t)}/waypoint/preview`, body),
  neither: (id, t, modelVersion) => request('POST', `${task(id, t)}/neither`, { model_version: modelVersion }),
  satisfied: (id, t, score, modelVersion) => request('POST', `${task(id, t)}/satisfied`, { score, model_version: modelVersion }),
  undo: (id) => request('POST', `${session(id)}/undo`, {}),
  /// The page shows task t to its user now: the task's clock starts (the first time only).
  shown: (id, t) => request('POST', `${task(id, t)}/shown`, {}),
  study: () => request('GET', '/api/study'),
  /// Why the session's model ranks trajectory a above or below b (feature groups, in words).
  explain: (id, t, a, b) => request('GET', `${task(id, t)}/explain?a=${encodeURIComponent(a)}&b=${encodeURIComponent(b)}`),
  robotUrl: (id, t) => `${session(id)}/robot.urdf?task=${t}`,
  meshBase: (id) => `${session(id)}/meshes`,
  /// The bytes of a file the server names, such as a scene mesh of a task's scene_meshes.
  bytes: (url) => request('GET', url, undefined, true),
};
