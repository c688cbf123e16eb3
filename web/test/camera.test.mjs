// The page's camera maths against the engine (`node --test test/` from web/;
// no package needed). The pixel → normalised pairs of radial-pairs.json are
// checked against `Intrinsics::normalise` by tests/integration/service/web.rs.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import {
  borderPixels,
  distort,
  frustumCorners,
  imageSurface,
  intrinsicsOf,
  normalise,
  outlineBow,
  project,
  rotationFromWxyz,
  undistort,
} from '../src/camera.js';
import { cameraModelRows, lensWords } from '../src/camera_words.js';

const reference = JSON.parse(readFileSync(new URL('./radial-pairs.json', import.meta.url), 'utf8'));
const K = reference.intrinsics;
const PINHOLE = { ...K, k1: 0, k2: 0 };
// A camera turned a little about every axis, away from the origin.
const POSE = { rotation_wxyz: [0.95, 0.1, -0.2, 0.15], translation: [0.4, -1.2, 3.5] };

const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: ${a} vs ${b} (tolerance ${tol})`);

/** World point → camera frame (x_cam = R·x_world + t). */
function toCamera(pose, p) {
  const r = rotationFromWxyz(pose.rotation_wxyz);
  return r.map((row, i) => row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + pose.translation[i]);
}

test('pixels undistort as the engine undistorts them (k1 = −0.12, k2 = 0.03, fx ≠ fy, off-centre)', () => {
  assert.ok(reference.pairs.length >= 8);
  for (const { pixel, normalised } of reference.pairs) {
    const n = normalise(K, pixel);
    assert.ok(n, `no ray for ${pixel}`);
    close(n[0], normalised[0], 1e-12, `x of ${pixel}`);
    close(n[1], normalised[1], 1e-12, `y of ${pixel}`);
  }
});

test('undistort inverts distort across the image and beyond its corners', () => {
  for (let i = 0; i <= 20; i++) {
    for (let j = 0; j <= 20; j++) {
      const p = [-0.9 + (1.8 * i) / 20, -0.7 + (1.4 * j) / 20];
      const back = undistort(distort(p, K), K);
      close(back[0], p[0], 1e-12, `x of ${p}`);
      close(back[1], p[1], 1e-12, `y of ${p}`);
    }
  }
  // No lens: the identity, with no iteration.
  assert.deepEqual(undistort([0.3, -0.2], PINHOLE), [0.3, -0.2]);
});

test('a decentred lens (p1, p2): undistort inverts distort, and distort is the OPENCV formula', () => {
  // sceaux's Kodak, fitted between its photos and their undistorted twins.
  const k = { k1: -0.26, k2: 0.35, p1: 0.0018, p2: -0.0009 };
  for (const [x, y] of [[0.3, -0.2], [-0.45, 0.35], [0.05, 0.5]]) {
    const r2 = x * x + y * y;
    const d = 1 + k.k1 * r2 + k.k2 * r2 * r2;
    const expected = [x * d + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x), y * d + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y];
    const got = distort([x, y], k);
    close(got[0], expected[0], 1e-15, 'x');
    close(got[1], expected[1], 1e-15, 'y');
    const back = undistort(got, k);
    close(back[0], x, 1e-10, 'x back');
    close(back[1], y, 1e-10, 'y back');
  }
  const m = intrinsicsOf({ width: 640, height: 480, intrinsics: { fx: 500, fy: 500, cx: 320, cy: 240, ...k } });
  assert.equal(m.p1, 0.0018);
  assert.match(lensWords(m), /p1 0\.00180, p2 -0\.00090 \(decentred\)/);
});

test('undistort gives null where the lens folds the image (no undistorted point lands there)', () => {
  // k1 = −0.5: the distorted radius r·(1 − 0.5 r²) peaks at 0.544 (r² = 2/3).
  const folding = { k1: -0.5, k2: 0 };
  assert.equal(undistort([0.7, 0], folding), null);
  assert.ok(undistort([0.5, 0], folding));
});

test('the border is sampled 16 times a side, clockwise from the top-left corner, each corner once', () => {
  const b = borderPixels(640, 480, 16);
  assert.equal(b.length, 64);
  assert.deepEqual(b[0], [0, 0]);
  assert.deepEqual(b[16], [640, 0]);
  assert.deepEqual(b[32], [640, 480]);
  assert.deepEqual(b[48], [0, 480]);
  assert.deepEqual(b[8], [320, 0]);
  assert.equal(new Set(b.map((p) => p.join())).size, 64);
});

test('the photo surface: every vertex lies on its pixel\'s ray, at the given depth, with that pixel as uv', () => {
  const depth = 2.5;
  const s = imageSurface(K, POSE, depth, 16);
  assert.equal(s.points.length, 17 * 17);
  assert.equal(s.uvs.length, 17 * 17);
  assert.equal(s.triangles.length, 16 * 16 * 6);
  assert.equal(s.outline.length, 64);
  assert.equal(s.unresolved, 0);
  for (let v = 0; v < s.points.length; v++) {
    const inCam = toCamera(POSE, s.points[v]);
    close(inCam[2], depth, 1e-9, `depth of vertex ${v}`);
    const px = project(K, inCam);
    const [su, sv] = s.uvs[v];
    close(px[0], su * K.width, 1e-7, `u of vertex ${v}`);
    close(px[1], (1 - sv) * K.height, 1e-7, `v of vertex ${v}`);
  }
  // The outline is the border of borderPixels, and the corners are its corners.
  const border = borderPixels(K.width, K.height, 16);
  s.outline.forEach((p, i) => {
    const px = project(K, toCamera(POSE, p));
    close(px[0], border[i][0], 1e-7, `outline ${i} u`);
    close(px[1], border[i][1], 1e-7, `outline ${i} v`);
  });
  [0, 16, 32, 48].forEach((i, c) => assert.deepEqual(s.corners[c], s.outline[i]));
  // The camera centre: −Rᵀ·t maps to the camera's origin.
  toCamera(POSE, s.centre).forEach((x, i) => close(x, 0, 1e-12, `centre ${i}`));
});

test('without a lens the surface is the pinhole frustum\'s far face, and its outline is straight', () => {
  const s = imageSurface(PINHOLE, POSE, 2.5, 16);
  const { centre, corners } = frustumCorners(PINHOLE, POSE, 2.5);
  centre.forEach((x, i) => close(x, s.centre[i], 1e-12, `centre ${i}`));
  corners.forEach((c, j) => c.forEach((x, i) => close(x, s.corners[j][i], 1e-12, `corner ${j}`)));
  assert.ok(outlineBow(s.outlineNormalised, 16) < 1e-12);
});

test('barrel distortion bends the drawn outline inwards, by about 1.7 % of a side', () => {
  const s = imageSurface(K, POSE, 2.5, 16);
  const bow = outlineBow(s.outlineNormalised, 16);
  assert.ok(bow > 0.012 && bow < 0.025, `bow ${bow}`);
  // The top edge's middle sits below (nearer the centre than) the line between its corners.
  const [tl, mid, tr] = [s.outlineNormalised[0], s.outlineNormalised[8], s.outlineNormalised[16]];
  const chordY = tl[1] + ((tr[1] - tl[1]) * (mid[0] - tl[0])) / (tr[0] - tl[0]);
  assert.ok(mid[1] > chordY + 0.01, `middle ${mid[1]} vs chord ${chordY}`);
});

test('a result\'s camera model: its intrinsics when present, else its focal and principal point', () => {
  const base = { width: 640, height: 480, focal_px: 510, principal_point: [320, 240] };
  assert.deepEqual(intrinsicsOf(base), { width: 640, height: 480, fx: 510, fy: 510, cx: 320, cy: 240, k1: 0, k2: 0, p1: 0, p2: 0 });
  const full = { ...base, intrinsics: { fx: 500, fy: 520, cx: 331.5, cy: 236.25, k1: -0.12, k2: 0.03, principal_point_source: 'calibration', distortion_source: 'calibration' } };
  assert.deepEqual(intrinsicsOf(full), { ...K, p1: 0, p2: 0 });
});

test('the result table names fx and fy, the principal point\'s offset, the lens and where each came from', () => {
  const cam = {
    width: 640,
    height: 480,
    focal_px: 509.9,
    principal_point: [331.5, 236.25],
    focal_source: 'calibration',
    intrinsics: { fx: 500, fy: 520, cx: 331.5, cy: 236.25, k1: -0.12, k2: 0.03, principal_point_source: 'calibration', distortion_source: 'prior' },
  };
  const rows = Object.fromEntries(cameraModelRows(cam, intrinsicsOf(cam), 800));
  assert.match(rows['Focal length'], /^fx 500\.0 px, fy 520\.0 px/);
  assert.match(rows['Focal length from'], /checked against/);
  assert.equal(rows['Principal point'], 'x 331.5, y 236.3 px (from the centre: 1.8 % of the width right, 0.8 % of the height up)');
  assert.match(rows['Principal point from'], /off the image centre/);
  assert.match(rows['Lens distortion'], /^k1 -0\.1200, k2 0\.0300: barrel, the farthest corner drawn \d+\.\d % nearer the centre/);
  assert.match(rows['Lens distortion from'], /^none assumed/);
  // Undistorted, the field of view is wider than the pinhole's 2·atan(320 / 500) = 65.2°.
  const fov = Number(rows['Field of view'].split('°')[0]);
  assert.ok(fov > 66 && fov < 75, rows['Field of view']);

  const plain = { width: 640, height: 480, focal_px: 500, principal_point: [320, 240] };
  const old = Object.fromEntries(cameraModelRows(plain, intrinsicsOf(plain), 800));
  assert.equal(old['Focal length'], '500.0 px (about 27 mm in 35 mm terms)');
  assert.equal(old['Field of view'], '65.2° across');
  assert.equal(old['Principal point'], 'x 320.0, y 240.0 px (the image centre)');
  assert.equal(old['Lens distortion'], undefined, 'a result without intrinsics says nothing of a lens');
  assert.equal(lensWords({ ...PINHOLE }), 'none (k1 0.0000, k2 0.0000: a pinhole)');
});

test('the stated accuracy reads in plain words, in the units of the location', async () => {
  const { accuracyWords } = await import('../src/camera_words.js');
  const q = { position_accuracy: 0.043, position_accuracy_m: 0.043, rotation_accuracy_deg: 0.31 };
  assert.equal(accuracyWords(q, 'm'), 'within about 4.3 cm and 0.31° (about 68 % of such answers are that close)');
  assert.match(accuracyWords({ ...q, position_accuracy: 2.5, position_accuracy_m: 2.5 }, 'm'), /^within about 2\.5 m /);
  assert.match(accuracyWords({ ...q, position_accuracy: 0.004, position_accuracy_m: 0.004 }, 'm'), /^within about 4 mm /);
  assert.match(accuracyWords({ ...q, position_accuracy_m: null, position_accuracy: 0.0123 }, 'sfm'), /^within about 0\.012 model units /);
  assert.equal(accuracyWords(null, 'm'), null);
});
