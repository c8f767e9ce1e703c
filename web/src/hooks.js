// The interface's hook for the browser test and for scripting it from the console
// (window.coactive): what it shows, and a few of its controls.
import * as THREE from 'three';

const $ = (id) => document.getElementById(id);

/// The hook over the page's state, its 3-D view, its session watch and previews;
/// `placeGizmo()` puts the gizmo on the waypoint the panel names.
export function consoleHooks({ state, view, sync, previews, placeGizmo }) {
  return {
    ready: false,
    state,
    ranking: () => state.ranking.map((entry) => entry.id),
    lastError: () => state.lastError,
    busy: () => state.busy,
    /// The id of the candidate the arm is animated along.
    selected: () => view.selected,
    /// Client coordinates of the gizmo's handle, after putting it on waypoint i when given.
    waypointScreenPosition(i) {
      if (i !== undefined && i !== Number($('waypoint-index').value)) {
        $('waypoint-index').value = i;
        placeGizmo();
      }
      view.camera.updateMatrixWorld();
      return view.screenPosition();
    },
    setPlaying: (playing) => view.setPlaying(playing),
    /// The task's objects and the held object as drawn: [{name, type, held, drawn, min, max}].
    sceneObjects: () => view.describeScene(),
    /// The point the camera orbits: [x, y, z].
    cameraTarget: () => view.orbit.target.toArray(),
    /// How the drawn paths sit in the view: {target, inside, heightShare}.
    framing: () => view.framing(),
    /// Moves the camera `scale` times as far from the point it orbits (a zoom).
    zoom: (scale) => {
      view.camera.position.sub(view.orbit.target).multiplyScalar(scale).add(view.orbit.target);
      view.orbit.update();
    },
    /// Puts the camera at the gizmo's handle plus `offset` ([x, y, z], m), looking at the
    /// handle; returns where the camera was, for setCamera.
    viewGizmoFrom: (offset) => {
      const before = { position: view.camera.position.toArray(), target: view.orbit.target.toArray() };
      view.orbit.target.copy(view.handle.position);
      view.camera.position.copy(view.handle.position).add(new THREE.Vector3(...offset));
      view.orbit.update();
      view.camera.updateMatrixWorld();
      return before;
    },
    /// Puts the camera at `position`, looking at `target` (both [x, y, z]).
    setCamera: ({ position, target }) => {
      view.orbit.target.fromArray(target);
      view.camera.position.fromArray(position);
      view.orbit.update();
      view.camera.updateMatrixWorld();
    },
    /// The gizmo's handle in the world ([x, y, z]) and the handle part the pointer is on or drags.
    gizmoPosition: () => view.handle.position.toArray(),
    /// Client coordinates of a point of the world ([x, y, z]).
    screenOf: (point) => {
      view.camera.updateMatrixWorld();
      return view.screenPosition(new THREE.Vector3(...point));
    },
    gizmoAxis: () => view.gizmo.axis,
    /// Joints of the robot model drawn (0 until its URDF is loaded).
    robotJoints: () => (view.robot ? Object.keys(view.robot.joints).length : 0),
    robotDrawn: () => view.robotFrames > 0, // a frame with the robot has been drawn
    /// The watch on the session: {polls, updates, inFlight}.
    sync: () => sync.stats(),
    /// Waypoint previews: requests sent and the last answer.
    previews: () => previews.stats(),
    /// The arm's drawn value of each chain joint (the task's joint order).
    armJoints: () => (view.robot ? view.jointNames.map((name) => (view.robot.joints[name] ? view.robot.joints[name].angle : null)) : []),
  };
}
