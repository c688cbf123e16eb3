// The camera model of a result in plain words, for the result table (pure:
// node tests it).
import { normalise } from './camera.js';

// Where the focal length came from (CameraResult::focal_source).
const FOCAL_SOURCES = {
  known: 'as given with the photo',
  calibration: 'the model, and checked against the photo\'s reconstruction',
  reconstruction: 'the photo\'s reconstruction with its neighbours (the model left it loose; not checked independently)',
};

// Where the principal point and the lens came from (IntrinsicsResult's sources).
const PRINCIPAL_POINT_SOURCES = {
  known: 'as given with the photo',
  calibration: 'the model: the matched points placed it off the image centre',
  prior: 'held at the image centre (the matched points did not ask to move it)',
};
const LENS_SOURCES = {
  known: 'as given with the photo',
  calibration: 'the model: the matched points fit a lens clearly better than a pinhole',
  prior: 'none assumed (a lens did not fit the matched points better than a pinhole)',
  reconstruction: 'the photo\'s reconstruction with its neighbours (the mesh\'s points left it loose; checked on them)',
};

export const fmt = (x, digits = 2) => (Number.isFinite(x) ? x.toFixed(digits) : '—');
export const deg = (rad) => (rad * 180) / Math.PI;

/** A signed share of `size`, in words: "2.5 % of the width right". */
function offsetWords(delta, size, dimension, plus, minus) {
  const share = (100 * delta) / size;
  return `${fmt(Math.abs(share), 1)} % of the ${dimension} ${share >= 0 ? plus : minus}`;
}

/**
 * The rows of the camera model: focal length(s), field of view, principal
 * point and its offset from the centre, the lens, and where each came from.
 * `m` = intrinsicsOf(cam).
 */
export function cameraModelRows(cam, m, diag) {
  const rows = [];
  const square = Math.abs(m.fx - m.fy) <= 1e-9 * Math.max(m.fx, m.fy);
  const mm = `about ${fmt((Math.sqrt(m.fx * m.fy) * 43.27) / diag, 0)} mm in 35 mm terms`;
  rows.push([
    'Focal length',
    square ? `${fmt(m.fx, 1)} px (${mm})` : `fx ${fmt(m.fx, 1)} px, fy ${fmt(m.fy, 1)} px (${mm}; pixels ${fmt(m.fy / m.fx, 3)} times as tall as wide)`,
  ]);
  const focalSource = FOCAL_SOURCES[cam.focal_source];
  if (focalSource) rows.push(['Focal length from', focalSource]);
  // Across the image through the principal point, along the undistorted rays.
  const left = normalise(m, [0, m.cy]);
  const right = normalise(m, [m.width, m.cy]);
  const across = left && right ? Math.atan(-left[0]) + Math.atan(right[0]) : 2 * Math.atan(m.width / (2 * m.fx));
  rows.push(['Field of view', `${fmt(deg(across), 1)}° across`]);
  const dx = m.cx - m.width / 2;
  const dy = m.cy - m.height / 2;
  const centred = Math.abs(dx) < 5e-4 * m.width && Math.abs(dy) < 5e-4 * m.height;
  rows.push([
    'Principal point',
    `x ${fmt(m.cx, 1)}, y ${fmt(m.cy, 1)} px (${
      centred
        ? 'the image centre'
        : `from the centre: ${offsetWords(dx, m.width, 'width', 'right', 'left')}, ${offsetWords(dy, m.height, 'height', 'down', 'up')}`
    })`,
  ]);
  const intr = cam.intrinsics;
  const ppSource = intr && PRINCIPAL_POINT_SOURCES[intr.principal_point_source];
  if (ppSource) rows.push(['Principal point from', ppSource]);
  if (intr) {
    rows.push(['Lens distortion', lensWords(m)]);
    const lensSource = LENS_SOURCES[intr.distortion_source];
    if (lensSource) rows.push(['Lens distortion from', lensSource]);
  }
  return rows;
}

/** k1, k2 (and p1, p2 where the lens is decentred) and what the radial part does to the photo's farthest corner. */
export function lensWords(m) {
  const tangential = m.p1 || m.p2 ? `, p1 ${fmt(m.p1, 5)}, p2 ${fmt(m.p2, 5)} (decentred)` : '';
  const k = `k1 ${fmt(m.k1, 4)}, k2 ${fmt(m.k2, 4)}${tangential}`;
  if (!m.k1 && !m.k2 && !m.p1 && !m.p2) return `none (${k}: a pinhole)`;
  const corners = [
    [0, 0],
    [m.width, 0],
    [m.width, m.height],
    [0, m.height],
  ];
  const far = corners.reduce((a, b) => (Math.hypot(b[0] - m.cx, b[1] - m.cy) > Math.hypot(a[0] - m.cx, a[1] - m.cy) ? b : a));
  const n = normalise(m, far);
  if (!n) return `${k} (cannot be inverted at the image's corners)`;
  const r2 = n[0] * n[0] + n[1] * n[1];
  const shift = 100 * (m.k1 * r2 + m.k2 * r2 * r2);
  const kind = shift < 0 ? 'barrel' : 'pincushion';
  return `${k}: ${kind}, the farthest corner drawn ${fmt(Math.abs(shift), 1)} % ${shift < 0 ? 'nearer the centre' : 'farther out'} than through a pinhole`;
}


/** A length in plain words: "about 4 cm", "about 1.2 m", "about 0.012 model units". */
function aboutLength(x, metric) {
  if (!Number.isFinite(x)) return '—';
  // Two significant digits: a stated accuracy is not more exact than that.
  const round = (v) => String(Number(v.toPrecision(2)));
  if (!metric) return `about ${round(x)} model units`;
  if (x < 0.01) return `about ${round(x * 1000)} mm`;
  if (x < 1) return `about ${round(x * 100)} cm`;
  return `about ${round(x)} m`;
}

/**
 * How far to trust the camera (LocalizationResult::quality), in plain
 * words: "within about 4 cm and 0.3° (68 % of such answers)"; null without one.
 */
export function accuracyWords(quality, units) {
  if (!quality) return null;
  const metric = units === 'm' || Number.isFinite(quality.position_accuracy_m);
  const position = metric && Number.isFinite(quality.position_accuracy_m) ? quality.position_accuracy_m : quality.position_accuracy;
  return `within ${aboutLength(position, metric)} and ${fmt(quality.rotation_accuracy_deg, quality.rotation_accuracy_deg < 1 ? 2 : 1)}° (about 68 % of such answers are that close)`;
}
