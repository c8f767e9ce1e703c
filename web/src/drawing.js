// What the 3-D view draws with: the rank and attribute colours, poses, the scene's shapes and
// meshes, labels (and spreading them apart), warming the shader programs up, and disposing of
// what is no longer drawn. Used by view.js (and the colours by the panel).
import * as THREE from 'three';
import { CSS2DObject } from 'three/examples/jsm/renderers/CSS2DRenderer.js';
import { ColladaLoader } from 'three/examples/jsm/loaders/ColladaLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';

// Rank colours: dark and saturated where the attribute colours below are light or mid tones,
// told apart by lightness and by line pattern too (solid, dashed, dotted), so they read for
// colour-blind eyes (black, Okabe and Ito's blue and bluish green).
export const RANK_COLOURS = ['#222222', '#0072b2', '#009e73'];
export const RANK_PATTERNS = ['solid', 'dashed', 'dotted'];
export const RANK_DASHES = [null, [0.03, 0.015], [0.006, 0.012]];

export const ATTRIBUTE_COLOURS = {
  heavy: '#8d6e63',
  fragile: '#ba68c8',
  sharp: '#e53935',
  hot: '#ff8f00',
  liquid: '#4fc3f7',
  electronic: '#fdd835',
  human: '#81c784',
};
export const PLAIN_COLOUR = '#b0bec5';
export const SURFACE_COLOUR = '#d7ccc8';

/// The colour of an attribute; attributes of a scene's own vocabulary get a stable hue.
export function attributeColour(name) {
  if (ATTRIBUTE_COLOURS[name]) return ATTRIBUTE_COLOURS[name];
  let hash = 0;
  for (const c of name) hash = (hash * 31 + c.charCodeAt(0)) >>> 0;
  return `hsl(${hash % 360}, 60%, 60%)`;
}

export function objectColour(object) {
  const attributes = object.attributes || [];
  if (attributes.length) return attributeColour(attributes[0]);
  return object.surface ? SURFACE_COLOUR : PLAIN_COLOUR;
}

export const toVector = (p) => new THREE.Vector3(p[0], p[1], p[2]);
export const toQuaternion = (q) => (q ? new THREE.Quaternion(q[0], q[1], q[2], q[3]).normalize() : new THREE.Quaternion());

export function applyPose(object, pose) {
  object.position.copy(toVector(pose.position));
  object.quaternion.copy(toQuaternion(pose.orientation));
}

/// A mesh of a loaded geometry; with `flat`, normals from the triangles (STL files often
/// carry zero normals). Geometries without normals get them in View.meshTemplate.
export function withNormals(geometry, flat = false) {
  if (flat) geometry.computeVertexNormals();
  return new THREE.Mesh(geometry);
}

/// The mesh formats the browser draws: each turns the file's bytes into an object in the
/// file's own frame, as the server's collision geometry reads the file (so COLLADA's up axis
/// is ignored and its unit kept).
export const MESH_FORMATS = {
  stl: (bytes) => withNormals(new STLLoader().parse(bytes), true),
  ply: (bytes) => withNormals(new PLYLoader().parse(bytes)),
  obj: (bytes) => new OBJLoader().parse(new TextDecoder().decode(bytes)),
  dae: (bytes) => {
    const collada = new ColladaLoader().parse(new TextDecoder().decode(bytes), '');
    if (!collada) throw new Error('not a COLLADA document');
    collada.scene.rotation.set(0, 0, 0);
    return collada.scene;
  },
};

/// The wireframe marker standing for a mesh that is not drawn (yet).
export function meshMarker(material) {
  const marker = new THREE.Mesh(new THREE.IcosahedronGeometry(0.05, 1), material.clone());
  marker.material.wireframe = true;
  return marker;
}

/// A mesh for a box, cylinder or sphere; cylinders have their axis along local z as in the
/// scene format. Mesh shapes are drawn by View.shapeObject.
export function shapeMesh(shape, material) {
  let geometry;
  switch (shape.type) {
    case 'box':
      geometry = new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
      break;
    case 'cylinder':
      geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 32);
      geometry.rotateX(Math.PI / 2);
      break;
    case 'sphere':
      geometry = new THREE.SphereGeometry(shape.radius, 24, 16);
      break;
    default:
      return meshMarker(material);
  }
  return new THREE.Mesh(geometry, material);
}

export function shapeHeight(shape) {
  if (shape.type === 'box') return shape.size[2];
  if (shape.type === 'cylinder') return shape.length;
  if (shape.type === 'sphere') return 2 * shape.radius;
  return 0.1;
}

export function label(text, className = 'label') {
  const div = document.createElement('div');
  div.className = className;
  div.textContent = text;
  return new CSS2DObject(div);
}

export function disposeTree(root) {
  root.traverse((node) => {
    // Loaded mesh files are shared by every copy drawn (View.meshTemplates).
    if (node.geometry && !node.userData.sharedGeometry) node.geometry.dispose();
    if (node.material) (Array.isArray(node.material) ? node.material : [node.material]).forEach((m) => m.dispose());
    if (node.isCSS2DObject) node.element.remove();
  });
}

export function clearGroup(group) {
  for (const child of [...group.children]) {
    group.remove(child);
    disposeTree(child);
  }
}

/// Moves overlapping name labels apart (every frame): the objects' and the gizmo's
/// labels, each kept at its place or pushed just below the labels above it that it would
/// cover. Waypoint numbers are left where they are.
export function spreadLabels(container) {
  const boxes = [];
  for (const element of container.querySelectorAll('.label')) {
    if (/^\d+$/.test(element.textContent) || element.style.display === 'none') continue;
    const offset = Number(element.dataset.offset || 0);
    const rect = element.getBoundingClientRect();
    if (!rect.width) continue;
    boxes.push({ element, left: rect.left, right: rect.right, top: rect.top - offset, height: rect.height, offset });
  }
  boxes.sort((a, b) => a.top - b.top || a.left - b.left);
  const placed = [];
  for (const box of boxes) {
    let top = box.top;
    for (const other of placed)
      if (box.left < other.right && other.left < box.right && top < other.top + other.height + 1 && other.top < top + box.height)
        top = other.top + other.height + 1;
    placed.push({ ...box, top });
    const offset = Math.round(top - box.top);
    if (offset !== box.offset) {
      box.element.dataset.offset = String(offset);
      box.element.style.marginTop = `${offset}px`;
    }
  }
}

/// Compiles the shader programs the first view draws with (lit meshes, opaque and
/// transparent; plain and dashed lines; points) while its documents load, rather than
/// within its first frame: in a software renderer that is the frame's largest part. The
/// stand-ins leave the scene once compiled, or when the returned function is called (before
/// the first frame is drawn: the compilation has begun).
export function warmShaders(renderer, scene, camera) {
  const standIns = new THREE.Group();
  const box = new THREE.BoxGeometry(1e-6, 1e-6, 1e-6);
  const line = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(1e-6, 0, 0)]);
  const dashed = new THREE.Line(line, new THREE.LineDashedMaterial({ color: '#000000', dashSize: 1, gapSize: 1 }));
  dashed.computeLineDistances();
  standIns.add(
    new THREE.Mesh(box, new THREE.MeshStandardMaterial({ color: '#c9ced3', roughness: 0.6, metalness: 0.1 })),
    new THREE.Mesh(box, new THREE.MeshStandardMaterial({ color: '#c9ced3', transparent: true, opacity: 0.25, depthWrite: false })),
    new THREE.Line(line, new THREE.LineBasicMaterial({ color: '#000000' })),
    dashed,
    new THREE.Points(line, new THREE.PointsMaterial({ color: '#000000', size: 6, sizeAttenuation: false })),
  );
  scene.add(standIns);
  // Taken out of the scene, not disposed: disposing their materials would release the
  // programs they compiled.
  const done = () => scene.remove(standIns);
  Promise.resolve()
    .then(() => renderer.compileAsync(scene, camera))
    .then(done, done);
  return done;
}

/// The farthest (m) a drag may carry the gizmo's handle, starting at `origin`, for a pointer
/// motion of `pixels`: 2.5 times the width those pixels span at the handle's depth (as if the
/// axis dragged along were at least 24 degrees from the line of sight; along an axis or a plane
/// nearly edge-on to it, a few pixels would otherwise carry the handle far).
export function dragReach(camera, origin, pixels, viewportHeight) {
  const depth = camera.position.distanceTo(origin);
  const perPixel = (2 * depth * Math.tan((camera.fov * Math.PI) / 360)) / Math.max(1, viewportHeight);
  return 2.5 * pixels * perPixel;
}
