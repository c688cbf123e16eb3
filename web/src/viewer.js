// The 3D view of a location: its decimated mesh, the support photos' cameras as
// frusta, and the localized photo drawn on the far face of its own frustum,
// through its lens (camera.js has the maths).
//
// Frames: the service's cameras are cam_from_world (see camera.js). The
// mesh arrives recentred (x_world − origin) so that f32 on the GPU stays precise;
// everything drawn here is in that recentred frame.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { frustumCorners, imageSurface, intrinsicsOf, outlineBow, viewDirection } from './camera.js';

const BACKGROUND = 0xeef1f4;
const SUPPORT_COLOUR = 0x2a6fb0;
const QUERY_COLOUR = 0xd9480f;
// Border samples per side of the localized photo: enough for a lens's curve
// to look smooth, few enough to cost nothing (17² vertices).
const QUERY_SAMPLES_PER_SIDE = 16;

export class Viewer {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1000);
    this.site = null;
    this.query = null;
    this.controls = null;
    this.stats = { meshTriangles: 0, frusta: 0, query: false, queryLens: null, queryGrid: null, renders: 0 };
    new ResizeObserver(() => this.resize()).observe(container);
    container.addEventListener('keydown', (e) => this.onKey(e));
    this.resize();
  }

  resize() {
    const w = this.container.clientWidth || 300;
    const h = this.container.clientHeight || 200;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.stats.renders += 1;
  }

  /** Show a location: `scene` is the service's SceneDoc, `ply` the mesh file's bytes. */
  show(scene, ply) {
    this.clear();
    const origin = scene.origin;
    const local = (p) => new THREE.Vector3(p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]);
    const group = new THREE.Group();
    const geometry = new PLYLoader().parse(ply);
    geometry.computeVertexNormals();
    const mesh = new THREE.Mesh(
      geometry,
      new THREE.MeshStandardMaterial({ color: 0xc8c0b0, roughness: 0.95, metalness: 0, flatShading: true, side: THREE.DoubleSide }),
    );
    group.add(mesh);
    const min = local(scene.bounds_min);
    const max = local(scene.bounds_max);
    const diagonal = min.distanceTo(max) || 1;
    const up = new THREE.Vector3(...scene.up).normalize();

    // Lights: sky from `up`, and a lamp over the viewer's shoulder that follows it.
    const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8070, 1.6);
    hemi.position.copy(up);
    group.add(hemi);
    this.lamp = new THREE.DirectionalLight(0xffffff, 1.4);
    this.scene.add(this.lamp);
    this.scene.add(this.lamp.target);

    // Support cameras: one line set for all their frusta.
    const depth = diagonal * 0.05;
    const points = [];
    for (const c of scene.cameras) {
      const { centre, corners } = frustumCorners(c, c.cam_from_world, depth);
      const a = local(centre);
      const q = corners.map(local);
      for (let i = 0; i < 4; i++) points.push(a, q[i], q[i], q[(i + 1) % 4]);
    }
    if (points.length) {
      const lines = new THREE.LineSegments(
        new THREE.BufferGeometry().setFromPoints(points),
        new THREE.LineBasicMaterial({ color: SUPPORT_COLOUR }),
      );
      group.add(lines);
    }
    this.scene.add(group);
    this.site = { group, scene, diagonal, up, local, centre: min.clone().add(max).multiplyScalar(0.5) };
    this.stats.meshTriangles = geometry.index ? geometry.index.count / 3 : geometry.attributes.position.count / 3;
    this.stats.frusta = scene.cameras.length;

    this.camera.near = diagonal * 1e-3;
    this.camera.far = diagonal * 50;
    this.camera.up.copy(up);
    this.camera.updateProjectionMatrix();
    if (this.controls) this.controls.dispose();
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.frame());
    this.home();
  }

  /** The starting view: above the site, from the side its photos were taken from. */
  home() {
    const s = this.site;
    if (!s) return;
    const centres = s.scene.cameras.map((c) => s.local(c.position));
    const mean = new THREE.Vector3();
    centres.forEach((c) => mean.add(c));
    if (centres.length) mean.divideScalar(centres.length);
    let out = mean.clone().sub(s.centre);
    out.addScaledVector(s.up, -out.dot(s.up));
    // Stand well behind the photos' cameras and aim between them and the site,
    // so that the model and the frusta are both in view.
    const reach = out.length();
    let target = s.centre.clone();
    let distance = s.diagonal * 0.7;
    if (reach < s.diagonal * 0.05) {
      // Photos all around (or none): any horizontal direction will do.
      out = new THREE.Vector3(1, 0, 0).addScaledVector(s.up, -s.up.x);
      if (out.length() < 0.1) out = new THREE.Vector3(0, 1, 0).addScaledVector(s.up, -s.up.y);
    } else {
      target = s.centre.clone().addScaledVector(out, 0.35);
      distance = Math.max(distance, reach * 1.6);
    }
    out.normalize();
    const eye = target.clone().addScaledVector(out, distance).addScaledVector(s.up, distance * 0.5);
    this.camera.position.copy(eye);
    this.controls.target.copy(target);
    this.controls.update();
    this.frame();
  }

  /** Move the lamp with the viewer and draw. */
  frame() {
    if (this.lamp && this.site) {
      this.lamp.position.copy(this.camera.position).addScaledVector(this.site.up, this.site.diagonal * 0.5);
      this.lamp.target.position.copy(this.controls ? this.controls.target : this.site.centre);
    }
    this.render();
  }

  /**
   * Draw the localized photo: `camera` is the result's CameraResult, `imageUrl`
   * the photo (an object URL of the upload). The photo is a grid whose vertices
   * sit on the rays of its pixels through the camera's own model (its lens
   * undistorted, fx and fy apart), so the outline curves as the lens bends it
   * and the picture lands straight on the model. Resolves once the texture is drawn.
   */
  setQuery(camera, imageUrl) {
    if (!this.site) return Promise.resolve();
    this.clearQuery();
    const s = this.site;
    const k = intrinsicsOf(camera);
    const surface = imageSurface(k, camera.cam_from_world, s.diagonal * 0.12, QUERY_SAMPLES_PER_SIDE);
    const a = s.local(surface.centre);
    const outline = surface.outline.map(s.local);
    const points = [];
    // Rays to the corners, then the image's border as the lens bends it.
    for (const c of surface.corners) points.push(a, s.local(c));
    for (let i = 0; i < outline.length; i++) points.push(outline[i], outline[(i + 1) % outline.length]);
    const group = new THREE.Group();
    group.add(
      new THREE.LineSegments(
        new THREE.BufferGeometry().setFromPoints(points),
        new THREE.LineBasicMaterial({ color: QUERY_COLOUR, linewidth: 2 }),
      ),
    );
    // The photo on the grid of undistorted rays: each vertex carries its own pixel as uv.
    const grid = new THREE.BufferGeometry();
    grid.setAttribute('position', new THREE.Float32BufferAttribute(surface.points.flatMap((p) => s.local(p).toArray()), 3));
    grid.setAttribute('uv', new THREE.Float32BufferAttribute(surface.uvs.flat(), 2));
    grid.setIndex(surface.triangles);
    const material = new THREE.MeshBasicMaterial({ color: 0xffffff, side: THREE.DoubleSide, transparent: true, opacity: 0.92 });
    group.add(new THREE.Mesh(grid, material));
    this.scene.add(group);
    this.query = { group, material };
    this.stats.query = true;
    this.stats.queryLens = { k1: k.k1, k2: k.k2, fx: k.fx, fy: k.fy };
    this.stats.queryGrid = {
      vertices: surface.points.length,
      outline: surface.outline.length,
      unresolved: surface.unresolved,
      bow: outlineBow(surface.outlineNormalised, QUERY_SAMPLES_PER_SIDE),
    };
    this.frame();
    return new Promise((resolve) => {
      new THREE.TextureLoader().load(
        imageUrl,
        (texture) => {
          texture.colorSpace = THREE.SRGBColorSpace;
          material.map = texture;
          material.needsUpdate = true;
          this.frame();
          resolve();
        },
        undefined,
        () => resolve(),
      );
    });
  }

  /** Look through the localized camera (from a little behind it). */
  lookThroughQuery(camera) {
    if (!this.site || !this.controls) return;
    const s = this.site;
    const dir = new THREE.Vector3(...viewDirection(camera.cam_from_world));
    const eye = s.local(camera.position).addScaledVector(dir, -s.diagonal * 0.05);
    this.camera.position.copy(eye);
    this.controls.target.copy(eye.clone().addScaledVector(dir, s.diagonal * 0.3));
    this.controls.update();
    this.frame();
  }

  clearQuery() {
    if (!this.query) return;
    this.scene.remove(this.query.group);
    this.query.group.traverse((o) => o.geometry && o.geometry.dispose());
    if (this.query.material.map) this.query.material.map.dispose();
    this.query = null;
    this.stats.query = false;
    this.stats.queryLens = null;
    this.stats.queryGrid = null;
  }

  clear() {
    this.clearQuery();
    if (this.site) {
      this.scene.remove(this.site.group);
      this.site.group.traverse((o) => o.geometry && o.geometry.dispose());
    }
    if (this.lamp) {
      this.scene.remove(this.lamp, this.lamp.target);
      this.lamp = null;
    }
    this.site = null;
    this.stats.meshTriangles = 0;
    this.stats.frusta = 0;
  }

  /** Keyboard: arrows orbit, + and − zoom, 0 goes home. */
  onKey(e) {
    if (!this.site || !this.controls) return;
    const target = this.controls.target;
    const offset = this.camera.position.clone().sub(target);
    const step = Math.PI / 24;
    const up = this.site.up;
    let handled = true;
    if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
      offset.applyAxisAngle(up, e.key === 'ArrowLeft' ? -step : step);
    } else if (e.key === 'ArrowUp' || e.key === 'ArrowDown') {
      const side = new THREE.Vector3().crossVectors(up, offset).normalize();
      const turned = offset.clone().applyAxisAngle(side, e.key === 'ArrowUp' ? step : -step);
      // Stay off the poles, where orbiting flips.
      if (Math.abs(turned.clone().normalize().dot(up)) < 0.98) offset.copy(turned);
    } else if (e.key === '+' || e.key === '=') {
      offset.multiplyScalar(0.85);
    } else if (e.key === '-' || e.key === '_') {
      offset.multiplyScalar(1 / 0.85);
    } else if (e.key === '0') {
      this.home();
      e.preventDefault();
      return;
    } else {
      handled = false;
    }
    if (handled) {
      e.preventDefault();
      this.camera.position.copy(target).add(offset);
      this.controls.update();
      this.frame();
    }
  }

  /** Fraction of the canvas's pixels that differ from the background (for tests). */
  drawnFraction() {
    this.render();
    const c = this.renderer.domElement;
    const probe = document.createElement('canvas');
    probe.width = 64;
    probe.height = 64;
    const ctx = probe.getContext('2d');
    ctx.drawImage(c, 0, 0, 64, 64);
    const data = ctx.getImageData(0, 0, 64, 64).data;
    // The clear colour as stored (sRGB bytes), not THREE.Color's linear values.
    const [r0, g0, b0] = [(BACKGROUND >> 16) & 255, (BACKGROUND >> 8) & 255, BACKGROUND & 255];
    let drawn = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - r0) + Math.abs(data[i + 1] - g0) + Math.abs(data[i + 2] - b0) > 24) drawn++;
    }
    return drawn / (64 * 64);
  }
}
