// The 3D view: the task's scene, the robot, the top candidates' object paths with numbered
// waypoints, the arm animated along the selected candidate, and the waypoint gizmo.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import { CSS2DRenderer } from 'three/examples/jsm/renderers/CSS2DRenderer.js';
import URDFLoader from 'urdf-loader';
import {
  RANK_COLOURS, RANK_DASHES, PLAIN_COLOUR, attributeColour, objectColour, toVector, toQuaternion, applyPose, MESH_FORMATS,
  meshMarker, shapeMesh, shapeHeight, label, disposeTree, clearGroup, spreadLabels, warmShaders, dragReach,
} from './drawing.js';

export { RANK_COLOURS, RANK_PATTERNS, attributeColour, MESH_FORMATS } from './drawing.js';

export class View {
  /// `fetchBytes(url)` resolves with a file's bytes (scene meshes); `onError(error)` reports
  /// a mesh that cannot be drawn; `urlModifier(url)` rewrites the addresses of the robot's
  /// URDF and meshes before they are loaded (the server's access token).
  /// `onPreview(correction)` is called as the gizmo moves (drag or keys) with the correction
  /// its pose would send (null once it is back on its waypoint); showPreview() draws the
  /// server's answer.
  constructor(container, { onCorrection, onPreview, onPick, onSelect, onError, fetchBytes, urlModifier }) {
    this.container = container;
    this.onSelect = onSelect || (() => {});
    this.alternate = null; // [a, b] while an A/B playback runs
    this.onCorrection = onCorrection;
    this.onPreview = onPreview || (() => {});
    this.onPick = onPick;
    this.onError = onError;
    this.fetchBytes = fetchBytes;
    this.urlModifier = urlModifier || ((url) => url);
    this.meshTemplates = new Map(); // url -> Promise of the parsed file
    this.meshSources = {}; // object name -> {url, format} (the task's scene_meshes)

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.domElement.style.position = 'absolute';
    this.labels.domElement.style.top = '0';
    this.labels.domElement.style.pointerEvents = 'none';
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color('#e8ecef');
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.02, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.35, -2.1, 2.3);
    this.scene.add(new THREE.HemisphereLight('#ffffff', '#8d8d8d', 2.2));
    const sun = new THREE.DirectionalLight('#ffffff', 1.6);
    sun.position.set(1, -2, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 20, '#9aa4ab', '#c4cbd0');
    grid.rotateX(Math.PI / 2);
    this.scene.add(grid);

    this.sceneGroup = new THREE.Group();
    this.pathGroup = new THREE.Group();
    this.ghostGroup = new THREE.Group();
    this.scene.add(this.sceneGroup, this.pathGroup, this.ghostGroup);

    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.target.set(0.7, 0, 0.8);
    this.orbit.update();

    // The gizmo moves a handle standing for the tool frame of the chosen waypoint; a ghost of
    // the held object rides on it.
    this.handle = new THREE.Object3D();
    this.scene.add(this.handle);
    // The pointer, followed before the gizmo sees each event (these listeners come first).
    this.pointer = null;
    for (const type of ['pointerdown', 'pointermove'])
      this.renderer.domElement.addEventListener(type, (e) => (this.pointer = [e.clientX, e.clientY]));
    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setSize(0.9);
    this.drag = null; // {pointer, position} where a drag of the gizmo began
    this.gizmo.addEventListener('dragging-changed', (event) => {
      this.orbit.enabled = !event.value;
      this.drag = event.value ? { pointer: this.pointer && [...this.pointer], position: this.handle.position.clone() } : null;
      if (!event.value) this.releaseGizmo();
    });
    this.gizmo.addEventListener('objectChange', () => {
      this.limitDrag();
      this.gizmoMoved();
    });
    this.previewGroup = new THREE.Group();
    this.scene.add(this.previewGroup);
    this.previewQ = null; // joint values the arm shows while a correction is previewed
    this.ghost = null; // the held object's ghost on the gizmo
    this.scene.add(this.gizmo.getHelper());

    this.robot = null;
    this.robotUrl = null;
    this.heldObject = null;
    this.jointNames = [];
    this.candidates = []; // [{id, trajectory, colour}]
    this.selected = null;
    this.playing = true;
    this.clock = new THREE.Clock();
    this.time = 0;
    this.gizmoTarget = null; // {trajectory, index, start: Vector3}

    this.raycaster = new THREE.Raycaster();
    this.raycaster.params.Points.threshold = 0.02;
    let down = null;
    this.renderer.domElement.addEventListener('pointerdown', (e) => (down = [e.clientX, e.clientY]));
    this.renderer.domElement.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4 && !this.gizmo.dragging) this.pick(e);
      down = null;
    });

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    // Nothing is drawn until startDrawing(): a software-rendered frame takes tens of ms of the page's thread.
    this.drawing = false;
    this.robotFrames = 0; // frames drawn with the robot in them
    this.removeStandIns = warmShaders(this.renderer, this.scene, this.camera);
    this.renderer.setAnimationLoop(() => this.frame());
  }


  /// Starts drawing frames (once what the first view shows is loaded, or failed to).
  startDrawing() {
    this.removeStandIns(); // their programs are compiled or compiling by now
    this.drawing = true;
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (!w || !h) return;
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  /// The parsed mesh file at `source.url`, loaded once and shared by every copy drawn.
  meshTemplate(source, name) {
    let template = this.meshTemplates.get(source.url);
    if (!template) {
      template = this.fetchBytes(source.url)
        .then((bytes) => {
          const object = MESH_FORMATS[source.format](bytes);
          let triangles = 0;
          object.traverse((node) => {
            if (!node.geometry) return;
            node.userData.sharedGeometry = true;
            if (node.isMesh) {
              const g = node.geometry;
              if (!g.attributes.normal) g.computeVertexNormals(); // COLLADA files may have none
              triangles += (g.index ? g.index.count : g.attributes.position.count) / 3;
            }
          });
          if (!triangles) throw new Error('the file holds no triangles');
          return object;
        })
        .catch((error) => {
          this.meshTemplates.delete(source.url); // a later scene load tries again
          const status = error.status ? ` (HTTP ${error.status})` : '';
          this.onError(new Error(`the mesh of ${name} (${source.url}) cannot be drawn: ${error.message}${status}`));
          return null;
        });
      this.meshTemplates.set(source.url, template);
    }
    return template;
  }

  /// What draws a scene shape: for a box, cylinder or sphere its mesh; for a mesh shape a group
  /// that holds a marker until the mesh file is loaded, then the file's meshes at the shape's
  /// scale. `userData.drawn` says which ("box", ..., "mesh", "marker" or "loading"),
  /// `userData.ready` resolves with the drawn mesh's bounds in the object's frame (null when
  /// the marker stays) and `userData.note` says why a marker stays.
  shapeObject(shape, material, name) {
    if (shape.type !== 'mesh') {
      const mesh = shapeMesh(shape, material);
      mesh.userData.drawn = shape.type;
      return mesh;
    }
    const group = new THREE.Group();
    const marker = meshMarker(material);
    group.add(marker);
    const source = this.meshSources[name];
    if (!source || !MESH_FORMATS[source.format]) {
      const format = source ? source.format || 'extension-less' : 'unserved';
      group.userData = { drawn: 'marker', note: `${format} mesh, shown as a marker`, ready: Promise.resolve(null) };
      return group;
    }
    group.userData.drawn = 'loading';
    // Mesh files do not always wind their triangles consistently.
    material.side = THREE.DoubleSide;
    group.userData.ready = this.meshTemplate(source, name).then((template) => {
      if (!template) {
        group.userData.drawn = 'marker';
        group.userData.note = 'mesh not loaded, shown as a marker';
        return null;
      }
      const scaled = new THREE.Group();
      scaled.scale.fromArray(shape.scale || [1, 1, 1]);
      scaled.add(template.clone());
      scaled.traverse((node) => {
        if (node.isMesh) node.material = material;
      });
      scaled.updateMatrixWorld(true);
      const bounds = new THREE.Box3().setFromObject(scaled);
      group.remove(marker);
      disposeTree(marker);
      group.add(scaled);
      group.userData.drawn = 'mesh';
      return bounds;
    });
    return group;
  }

  /// Puts an object's label above it: above the shape, or above the loaded mesh's bounds.
  placeLabel(object, tag, shape) {
    tag.position.set(0, 0, shapeHeight(shape) / 2 + 0.04);
    const base = tag.element.textContent;
    if (object.userData.note) tag.element.textContent = `${base} — ${object.userData.note}`;
    if (object.userData.ready)
      object.userData.ready.then((bounds) => {
        if (bounds) tag.position.set(0, 0, bounds.max.z + 0.04);
        else if (object.userData.note) tag.element.textContent = `${base} — ${object.userData.note}`;
      });
  }

  /// The drawn scene objects and the held object, for tests: name, shape type, what draws it
  /// (see shapeObject) and its world bounds (min and max corners, labels left out).
  describeScene() {
    return this.sceneGroup.children
      .filter((child) => child.userData.sceneObject)
      .map((child) => {
        child.updateMatrixWorld(true);
        const bounds = new THREE.Box3().setFromObject(child);
        return {
          name: child.userData.sceneObject,
          type: child.userData.shapeType,
          held: child === this.heldObject,
          drawn: child.userData.drawn,
          min: bounds.min.toArray(),
          max: bounds.max.toArray(),
        };
      });
  }

  /// The environment objects (coloured by attribute, labelled) and the held object. `meshes`
  /// maps object names to their mesh files ({url, format}, the task's scene_meshes).
  setScene(sceneJson, meshes = {}) {
    clearGroup(this.sceneGroup);
    this.pathsFramed = false;  // the next candidates frame the view
    this.meshSources = meshes;
    const wanted = new Set(Object.values(meshes).map((source) => source.url));
    for (const url of [...this.meshTemplates.keys()]) {
      if (wanted.has(url)) continue;
      this.meshTemplates.get(url).then((template) => {
        if (!template) return;
        template.traverse((node) => {
          if (node.geometry) node.geometry.dispose();
        });
      });
      this.meshTemplates.delete(url);
    }
    for (const object of sceneJson.objects || []) {
      const material = new THREE.MeshStandardMaterial({
        color: objectColour(object),
        roughness: 0.8,
        transparent: true,
        opacity: object.attributes && object.attributes.includes('human') ? 0.6 : 0.92,
      });
      const mesh = this.shapeObject(object.shape, material, object.name);
      applyPose(mesh, object.pose);
      mesh.name = object.name;
      mesh.userData.sceneObject = object.name;
      mesh.userData.shapeType = object.shape.type;
      if (!object.surface) {
        const tag = label(object.name + (object.attributes && object.attributes.length ? ` (${object.attributes.join(', ')})` : ''));
        mesh.add(tag);
        this.placeLabel(mesh, tag, object.shape);
      }
      this.sceneGroup.add(mesh);
    }
    const held = sceneJson.manipulated;
    this.heldShape = held.shape;
    this.heldName = held.name;
    this.heldColour = (held.attributes || []).length ? attributeColour(held.attributes[0]) : PLAIN_COLOUR;
    this.heldObject = this.shapeObject(held.shape, new THREE.MeshStandardMaterial({ color: this.heldColour, roughness: 0.5 }), held.name);
    this.heldObject.userData.sceneObject = held.name;
    this.heldObject.userData.shapeType = held.shape.type;
    const tag = label(held.name + ((held.attributes || []).length ? ` (${held.attributes.join(', ')})` : '') + ' — held');
    this.heldObject.add(tag);
    this.placeLabel(this.heldObject, tag, held.shape);
    this.sceneGroup.add(this.heldObject);
    // The goal pose, as an outline.
    const goal = this.shapeObject(held.shape, new THREE.MeshBasicMaterial({ color: '#2e7d32', wireframe: true }), held.name);
    applyPose(goal, held.goal);
    this.sceneGroup.add(goal);
    const table = this.sceneGroup.children.find((child) => sceneJson.table && child.userData.sceneObject === sceneJson.table);
    if (table) {
      this.aimAtTop(table);
      // A mesh table is measured once its file is drawn.
      if (table.userData.drawn === 'loading')
        table.userData.ready.then((bounds) => {
          if (bounds && table.parent === this.sceneGroup && !this.pathsFramed) this.aimAtTop(table);
        });
    }
  }

  /// Frames the candidates' paths: the camera orbits the middle of their bounds, from as far
  /// along its current direction as makes their bounding sphere fill most of the view (at
  /// least 15 cm of radius). Done once per scene, so the view does not jump at each ranking.
  framePaths() {
    const box = new THREE.Box3();
    for (const c of this.candidates) for (const w of c.trajectory.waypoints) box.expandByPoint(toVector(w.object.position));
    if (box.isEmpty()) return;
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(0.15, box.getBoundingSphere(new THREE.Sphere()).radius);
    const direction = this.camera.position.clone().sub(this.orbit.target).normalize();
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * this.camera.aspect));
    this.orbit.target.copy(centre);
    this.camera.position.copy(centre).addScaledVector(direction, (1.3 * radius) / Math.sin(fit / 2));
    this.orbit.update();
    this.pathsFramed = true;
  }

  /// How the paths sit in the view: whether every waypoint of the drawn paths projects inside
  /// it, and the share of the view's height their projections span.
  framing() {
    this.camera.updateMatrixWorld();
    let inside = true;
    let low = Infinity, high = -Infinity;
    for (const c of this.candidates)
      for (const w of c.trajectory.waypoints) {
        const p = toVector(w.object.position).project(this.camera);
        inside = inside && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1 && p.z < 1;
        low = Math.min(low, p.y);
        high = Math.max(high, p.y);
      }
    return { target: this.orbit.target.toArray(), inside, heightShare: (high - low) / 2 };
  }

  /// Points the camera at the middle of the top of a drawn object's world bounds.
  aimAtTop(object) {
    object.updateMatrixWorld(true);
    const bounds = new THREE.Box3().setFromObject(object);
    if (bounds.isEmpty()) return;
    const centre = bounds.getCenter(new THREE.Vector3());
    this.orbit.target.set(centre.x, centre.y, bounds.max.z);
    this.orbit.update();
  }

  /// Loads the robot's URDF (meshes through the server's mesh route) unless it is loaded.
  loadRobot(url, meshBase, lockedJoints, basePose) {
    const configure = (robot) => {
      applyPose(robot, basePose || { position: [0, 0, 0] });
      for (const [name, value] of Object.entries(lockedJoints || {})) if (robot.joints[name]) robot.setJointValue(name, value);
    };
    if (this.robotUrl === url && this.robot) {
      configure(this.robot);
      return Promise.resolve(this.robot);
    }
    if (this.robot) {
      this.scene.remove(this.robot);
      disposeTree(this.robot);
      this.robot = null;
    }
    this.robotUrl = url;
    const manager = new THREE.LoadingManager();
    manager.setURLModifier(this.urlModifier);
    const loader = new URDFLoader(manager);
    loader.packages = (pkg) => `${meshBase}/${pkg}`;
    // Collision geometry too: it is drawn when the URDF has no visual elements (the built-in
    // models have collision shapes only).
    loader.parseCollision = true;
    return new Promise((resolve, reject) => {
      loader.load(
        url,
        (robot) => {
          if (this.robotUrl !== url) return resolve(null);
          let visuals = 0;
          robot.traverse((node) => {
            if (node.isURDFVisual) ++visuals;
          });
          const material = new THREE.MeshStandardMaterial({ color: '#c9ced3', roughness: 0.6, metalness: 0.1 });
          robot.traverse((node) => {
            if (node.isURDFCollider) {
              node.visible = visuals === 0;
              node.traverse((child) => {
                if (child.isMesh) child.material = material;
              });
            }
          });
          configure(robot);
          this.robot = robot;
          this.scene.add(robot);
          resolve(robot);
        },
        undefined,
        (error) => reject(new Error(`the robot model ${url} cannot be loaded: ${error.message || error}`)),
      );
    });
  }

  /// The candidates to draw, best first: [{id, trajectory}] (at most three).
  setCandidates(candidates, jointNames) {
    this.jointNames = jointNames;
    this.candidates = candidates.map((c, i) => ({ ...c, colour: RANK_COLOURS[i % RANK_COLOURS.length] }));
    clearGroup(this.pathGroup);
    this.candidates.forEach((candidate, rank) => {
      const points = candidate.trajectory.waypoints.map((w) => toVector(w.object.position));
      const colour = new THREE.Color(candidate.colour);
      const dash = RANK_DASHES[rank % RANK_DASHES.length];
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), dash
        ? new THREE.LineDashedMaterial({ color: colour, dashSize: dash[0], gapSize: dash[1] })
        : new THREE.LineBasicMaterial({ color: colour }));
      if (dash) line.computeLineDistances();
      const dots = new THREE.Points(
        new THREE.BufferGeometry().setFromPoints(points),
        new THREE.PointsMaterial({ color: colour, size: rank === 0 ? 9 : 6, sizeAttenuation: false }),
      );
      dots.userData = { candidate: candidate.id, rank };
      this.pathGroup.add(line, dots);
    });
    if (!this.pathsFramed) this.framePaths();
    const ids = this.candidates.map((c) => c.id);
    if (!ids.includes(this.selected)) this.selected = ids[0] || null;
    this.select(this.selected);
  }

  /// The candidate the arm is animated along; ghosts of the held object at its numbered
  /// waypoints, and the numbers of that path only (the first, every fifth and the last, under
  /// the path so the held object's label does not cover them). Ends an A/B playback unless
  /// `alternating`.
  select(id, alternating = false) {
    if (!alternating) this.alternate = null;
    this.selected = id;
    this.time = 0;
    clearGroup(this.ghostGroup);
    const candidate = this.candidates.find((c) => c.id === id);
    this.onSelect(id, this.alternate);
    if (!candidate) return;
    const waypoints = candidate.trajectory.waypoints;
    waypoints.forEach((w, i) => {
      if (i % 5 && i !== waypoints.length - 1) return;
      const tag = label(String(i), 'label waypoint');
      tag.element.style.color = candidate.colour;
      tag.position.copy(toVector(w.object.position)).add(new THREE.Vector3(0, 0, -0.035));
      this.ghostGroup.add(tag);
    });
    waypoints.forEach((w, i) => {
      if (i % 5 && i !== waypoints.length - 1) return;
      const ghost = this.shapeObject(
        this.heldShape,
        new THREE.MeshStandardMaterial({ color: candidate.colour, transparent: true, opacity: 0.25, depthWrite: false }),
        this.heldName,
      );
      applyPose(ghost, w.object);
      this.ghostGroup.add(ghost);
    });
    this.pose(candidate.trajectory, 0);
  }

  setPlaying(playing) {
    this.playing = playing;
  }

  /// A/B playback: the arm plays candidate a, then b, then a again, ... until another is selected.
  playAlternately(a, b) {
    this.alternate = [a, b];
    this.playing = true;
    this.select(a, true);
  }

  /// Puts the arm and the held object at time `time` of `trajectory` (joint values and object
  /// pose interpolated between waypoints).
  pose(trajectory, time) {
    const w = trajectory.waypoints;
    let i = 0;
    while (i < w.length - 2 && w[i + 1].t < time) ++i;
    const span = Math.max(1e-9, w[i + 1].t - w[i].t);
    const f = Math.min(1, Math.max(0, (time - w[i].t) / span));
    if (this.robot) {
      this.jointNames.forEach((name, j) => {
        if (this.robot.joints[name]) this.robot.setJointValue(name, w[i].q[j] + f * (w[i + 1].q[j] - w[i].q[j]));
      });
    }
    if (this.heldObject) {
      this.heldObject.position.copy(toVector(w[i].object.position).lerp(toVector(w[i + 1].object.position), f));
      this.heldObject.quaternion.copy(toQuaternion(w[i].object.orientation).slerp(toQuaternion(w[i + 1].object.orientation), f));
    }
  }

  /// Puts the gizmo on waypoint `index` of `trajectory` (the top candidate).
  setGizmo(candidateId, index) {
    const candidate = this.candidates.find((c) => c.id === candidateId);
    const waypoint = candidate ? candidate.trajectory.waypoints[index] : undefined;
    this.clearPreview();
    if (!waypoint) {  // no open task (the marker goes with the gizmo), or no such waypoint
      this.gizmo.detach();
      clearGroup(this.handle);
      this.gizmoTarget = null;
      this.ghost = null;
      return;
    }
    applyPose(this.handle, waypoint.tool);
    this.handle.updateMatrixWorld(true);
    clearGroup(this.handle);
    // The held object rides on the tool frame: object = tool * (tool^-1 * object).
    const tool = new THREE.Matrix4().compose(toVector(waypoint.tool.position), toQuaternion(waypoint.tool.orientation), new THREE.Vector3(1, 1, 1));
    const object = new THREE.Matrix4().compose(toVector(waypoint.object.position), toQuaternion(waypoint.object.orientation), new THREE.Vector3(1, 1, 1));
    const relative = tool.clone().invert().multiply(object);
    const ghost = this.shapeObject(
      this.heldShape,
      new THREE.MeshStandardMaterial({ color: '#ff6f00', transparent: true, opacity: 0.6 }),
      this.heldName,
    );
    relative.decompose(ghost.position, ghost.quaternion, ghost.scale);
    this.ghost = ghost;
    const tag = label(`waypoint ${index}`, 'label waypoint');
    tag.element.style.color = '#e65100';
    tag.position.set(0, 0, 0.09);
    ghost.add(tag);
    this.handle.add(ghost);
    this.gizmo.attach(this.handle);
    this.gizmoTarget = { trajectory: candidateId, index, start: this.handle.position.clone(), startQuaternion: this.handle.quaternion.clone() };
  }

  setGizmoMode(mode) {
    this.gizmo.setMode(mode);
  }

  /// Moves the gizmo's handle by (dx, dy, dz) metres in the world, as a drag would (sent by
  /// releaseGizmo); false when no gizmo is shown.
  nudgeGizmo(dx, dy, dz) {
    if (!this.gizmoTarget) return false;
    this.handle.position.add(new THREE.Vector3(dx, dy, dz));
    this.gizmoMoved();
    return true;
  }

  resetGizmo() {
    if (!this.gizmoTarget) return;
    this.handle.position.copy(this.gizmoTarget.start);
    this.handle.quaternion.copy(this.gizmoTarget.startQuaternion);
    this.clearPreview();
  }

  /// The correction the gizmo's pose stands for, or null when it has not moved.
  gizmoCorrection() {
    const target = this.gizmoTarget;
    if (!target) return null;
    const moved = this.handle.position.distanceTo(target.start) > 1e-4 || this.handle.quaternion.angleTo(target.startQuaternion) > 1e-4;
    if (!moved) return null;
    const q = this.handle.quaternion;
    return {
      trajectory: target.trajectory,
      index: target.index,
      tool: { position: this.handle.position.toArray(), orientation: [q.x, q.y, q.z, q.w] },
    };
  }

  /// Keeps a drag of the gizmo's handle within dragReach of the pointer's motion (drawing.js).
  limitDrag() {
    if (!this.drag || !this.drag.pointer || !this.pointer || this.gizmo.mode !== 'translate') return;
    const pixels = Math.hypot(this.pointer[0] - this.drag.pointer[0], this.pointer[1] - this.drag.pointer[1]);
    const most = dragReach(this.camera, this.drag.position, pixels, this.renderer.domElement.clientHeight);
    const offset = this.handle.position.clone().sub(this.drag.position);
    if (offset.length() > most) this.handle.position.copy(this.drag.position).add(offset.setLength(most));
  }

  gizmoMoved() {
    const correction = this.gizmoCorrection();
    if (!correction) this.clearPreview(); // back on its waypoint: nothing to preview
    this.onPreview(correction);
  }

  releaseGizmo() {
    const correction = this.gizmoCorrection();
    if (correction) this.onCorrection(correction);
  }

  /// Shows the server's preview of a correction (POST .../waypoint/preview): the arm at the
  /// solved configuration, the bent path over the waypoints it changes, and the ghost red when
  /// the pose is out of reach, amber when the path cannot bend there (the robot would re-plan).
  showPreview(preview) {
    clearGroup(this.previewGroup);
    this.previewQ = preview.reachable && preview.q ? preview.q : null;
    if (this.previewQ && this.robot)
      this.jointNames.forEach((name, j) => {
        if (this.robot.joints[name]) this.robot.setJointValue(name, this.previewQ[j]);
      });
    const tint = !preview.reachable ? '#c62828' : preview.bend ? '#ff6f00' : '#f9a825';
    if (this.ghost) this.ghost.traverse((o) => o.material && o.material.color && o.material.color.set(tint));
    const candidate = this.candidates.find((c) => c.id === preview.trajectory);
    if (preview.object_path && candidate) {
      const w = candidate.trajectory.waypoints;
      const [first, last] = preview.changed;
      // From the last unchanged waypoint before to the first unchanged one after.
      const points = [w[first - 1].object.position, ...preview.object_path, w[last + 1].object.position].map(toVector);
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
        new THREE.LineDashedMaterial({ color: '#ff6f00', dashSize: 0.015, gapSize: 0.01 }));
      line.computeLineDistances();
      this.previewGroup.add(line);
    }
  }

  clearPreview() {
    clearGroup(this.previewGroup);
    const candidate = this.previewQ && this.candidates.find((c) => c.id === this.selected);
    if (candidate) this.pose(candidate.trajectory, Math.min(this.time, candidate.trajectory.waypoints.at(-1).t)); // the arm back on its path
    this.previewQ = null;
    if (this.ghost) this.ghost.traverse((o) => o.material && o.material.color && o.material.color.set('#ff6f00'));
  }

  /// A click on a waypoint dot of a path: selects that candidate, or moves the gizmo there.
  pick(event) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const pointer = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(pointer, this.camera);
    const hits = this.raycaster.intersectObjects(this.pathGroup.children.filter((c) => c.isPoints));
    if (hits.length) this.onPick(hits[0].object.userData.candidate, hits[0].index);
  }

  /// Screen position (client coordinates) of a world point, or of the gizmo's handle.
  screenPosition(point = this.handle.position) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const p = point.clone().project(this.camera);
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  }

  frame() {
    const dt = this.clock.getDelta();
    if (!this.drawing) return;
    const candidate = this.candidates.find((c) => c.id === this.selected);
    if (candidate && this.playing && !this.gizmo.dragging && !this.previewQ) {
      const duration = candidate.trajectory.waypoints.at(-1).t;
      this.time += dt;
      if (this.time > duration + 1.0) {
        if (this.alternate) this.select(this.alternate[0] === this.selected ? this.alternate[1] : this.alternate[0], true);
        else this.time = 0;
      }
      this.pose(candidate.trajectory, Math.min(this.time, duration));
    }
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    spreadLabels(this.labels.domElement);
    if (this.robot) this.robotFrames += 1;
  }
}
