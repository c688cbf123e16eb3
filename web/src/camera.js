// The camera maths of the page, without three.js (so node can test it).
//
// Frames: the service's cameras are cam_from_world (x_cam = R·x_world + t; the
// camera looks down +z, x right, y down, pixel (0, 0) the top-left corner).
// The lens is COLMAP's OPENCV, as in the engine (`geometry::camera::Distortion`):
// a point (x, y, z) in the camera, (x', y') = (x/z, y/z), r² = x'² + y'²,
// d = 1 + k1 r² + k2 r⁴, lands on pixel
//   u = fx·(x'·d + 2 p1 x'y' + p2 (r² + 2x'²)) + cx,
//   v = fy·(y'·d + p1 (r² + 2y'²) + 2 p2 x'y') + cy
// (p1 = p2 = 0 is COLMAP's RADIAL, what most results carry).

/** Row-major 3×3 rotation of a unit quaternion [w, x, y, z]. */
export function rotationFromWxyz([w, x, y, z]) {
  const n = Math.hypot(w, x, y, z) || 1;
  [w, x, y, z] = [w / n, x / n, y / n, z / n];
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}

/** Rᵀ·v for a row-major R. */
function transposeTimes(r, v) {
  return [0, 1, 2].map((j) => r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2]);
}

/** The viewing direction (camera +z) in the world. */
export function viewDirection(camFromWorld) {
  return transposeTimes(rotationFromWxyz(camFromWorld.rotation_wxyz), [0, 0, 1]);
}

/** The camera centre in the world: −Rᵀ·t. */
export function cameraCentre(pose) {
  return transposeTimes(rotationFromWxyz(pose.rotation_wxyz), pose.translation).map((c) => -c);
}

/**
 * The whole camera model of a result's CameraResult: `camera.intrinsics` when
 * the server sent it, else the summary fields (one focal, no lens) of results
 * stored before it did. → {width, height, fx, fy, cx, cy, k1, k2}.
 */
export function intrinsicsOf(camera) {
  const m = camera.intrinsics;
  if (m) {
    return {
      width: camera.width,
      height: camera.height,
      fx: m.fx,
      fy: m.fy,
      cx: m.cx,
      cy: m.cy,
      k1: m.k1 || 0,
      k2: m.k2 || 0,
      p1: m.p1 || 0,
      p2: m.p2 || 0,
    };
  }
  return {
    width: camera.width,
    height: camera.height,
    fx: camera.focal_px,
    fy: camera.focal_px,
    cx: camera.principal_point[0],
    cy: camera.principal_point[1],
    k1: 0,
    k2: 0,
    p1: 0,
    p2: 0,
  };
}

/** Distorted normalised coordinates of undistorted [x, y] (`Distortion::apply`). */
export function distort([x, y], k) {
  const r2 = x * x + y * y;
  const radial = 1 + k.k1 * r2 + k.k2 * r2 * r2;
  const p1 = k.p1 || 0;
  const p2 = k.p2 || 0;
  return [x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y];
}

/**
 * Undistorted [x, y] of distorted normalised coordinates, by the damped Newton
 * iteration of `Distortion::remove` (same steps, tolerances and limits, so the
 * page and the engine agree); null where it does not converge.
 */
export function undistort(distorted, k) {
  const p1 = k.p1 || 0;
  const p2 = k.p2 || 0;
  if (!k.k1 && !k.k2 && !p1 && !p2) return [distorted[0], distorted[1]];
  const [dx, dy] = distorted;
  const residualAt = (p) => {
    const a = distort(p, k);
    return Math.hypot(a[0] - dx, a[1] - dy);
  };
  let p = [dx, dy];
  for (let it = 0; it < 50; it++) {
    const a = distort(p, k);
    const f = [a[0] - dx, a[1] - dy];
    const residual = Math.hypot(f[0], f[1]);
    if (residual < 1e-14) return p;
    const [x, y] = p;
    const r2 = x * x + y * y;
    const radial = 1 + k.k1 * r2 + k.k2 * r2 * r2;
    const dRadial = k.k1 + 2 * k.k2 * r2; // d radial / d r²
    const j00 = radial + 2 * x * x * dRadial + 2 * p1 * y + 6 * p2 * x;
    const j01 = 2 * x * y * dRadial + 2 * p1 * x + 2 * p2 * y; // = j10
    const j11 = radial + 2 * y * y * dRadial + 6 * p1 * y + 2 * p2 * x;
    const det = j00 * j11 - j01 * j01;
    if (!(Math.abs(det) >= 1e-15) || !Number.isFinite(det)) return null;
    const step = [(j11 * f[0] - j01 * f[1]) / det, (-j01 * f[0] + j00 * f[1]) / det];
    // Damped: strong barrel distortion near the edge makes the full step overshoot.
    let scale = 1;
    for (;;) {
      const candidate = [p[0] - step[0] * scale, p[1] - step[1] * scale];
      if (residualAt(candidate) < residual || scale < 1e-3) {
        p = candidate;
        break;
      }
      scale *= 0.5;
    }
  }
  return residualAt(p) < 1e-9 ? p : null;
}

/** Undistorted normalised coordinates (x/z, y/z) of a pixel (`Intrinsics::normalise`); null where the lens cannot be inverted. */
export function normalise(k, [u, v]) {
  return undistort([(u - k.cx) / k.fx, (v - k.cy) / k.fy], k);
}

/** Pixel of a point in the camera frame (`Intrinsics::project`); null behind the camera. */
export function project(k, [x, y, z]) {
  if (!(z > 1e-12)) return null;
  const [xd, yd] = distort([x / z, y / z], k);
  return [k.fx * xd + k.cx, k.fy * yd + k.cy];
}

/**
 * The image border sampled `perSide` times per side, clockwise from the
 * top-left corner: the top edge left to right, the right edge down, the bottom
 * edge right to left, the left edge up (4·perSide pixels, each corner once).
 */
export function borderPixels(width, height, perSide) {
  const out = [];
  for (let i = 0; i < perSide; i++) out.push([(width * i) / perSide, 0]);
  for (let i = 0; i < perSide; i++) out.push([width, (height * i) / perSide]);
  for (let i = 0; i < perSide; i++) out.push([width - (width * i) / perSide, height]);
  for (let i = 0; i < perSide; i++) out.push([0, height - (height * i) / perSide]);
  return out;
}

/**
 * The photo as the camera saw it, at camera depth `depth` in the world: a grid
 * of (n + 1)² pixels (n = `perSide`) evenly over the image, each placed on its
 * undistorted ray, so that the photo drawn on the grid with `uvs` lands
 * straight on the model whatever its lens. `outline` is the grid's border in
 * the order of `borderPixels`, `corners` its four corners (top-left,
 * top-right, bottom-right, bottom-left). A pixel whose ray cannot be found
 * (a lens that folds the image, which the engine refuses) keeps its pinhole
 * ray and is counted in `unresolved`.
 * `k` as from `intrinsicsOf`; `pose` = {rotation_wxyz, translation}.
 */
export function imageSurface(k, pose, depth, perSide = 16) {
  const n = perSide;
  const r = rotationFromWxyz(pose.rotation_wxyz);
  const centre = cameraCentre(pose);
  const toWorld = ([x, y]) => {
    const d = transposeTimes(r, [x * depth, y * depth, depth]);
    return [d[0] + centre[0], d[1] + centre[1], d[2] + centre[2]];
  };
  const points = [];
  const uvs = [];
  const normalised = [];
  let unresolved = 0;
  for (let j = 0; j <= n; j++) {
    for (let i = 0; i <= n; i++) {
      const u = (k.width * i) / n;
      const v = (k.height * j) / n;
      let xy = normalise(k, [u, v]);
      if (!xy) {
        unresolved++;
        xy = [(u - k.cx) / k.fx, (v - k.cy) / k.fy];
      }
      normalised.push(xy);
      points.push(toWorld(xy));
      // Texture coordinates: the image's top-left corner is (0, 1).
      uvs.push([i / n, 1 - j / n]);
    }
  }
  const at = (i, j) => j * (n + 1) + i;
  const triangles = [];
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      triangles.push(at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i + 1, j));
    }
  }
  const border = [];
  for (let i = 0; i < n; i++) border.push(at(i, 0));
  for (let j = 0; j < n; j++) border.push(at(n, j));
  for (let i = n; i > 0; i--) border.push(at(i, n));
  for (let j = n; j > 0; j--) border.push(at(0, j));
  const corners = [at(0, 0), at(n, 0), at(n, n), at(0, n)].map((v) => points[v]);
  return {
    centre,
    points,
    uvs,
    triangles,
    outline: border.map((v) => points[v]),
    outlineNormalised: border.map((v) => normalised[v]),
    corners,
    unresolved,
  };
}

/**
 * How far the drawn outline bends: per side, the largest distance of its
 * samples from the straight line between its corners, as a share of the side's
 * length; the largest over the four sides. 0 for a pinhole; 0.017 for
 * k1 = −0.12, k2 = 0.03 on 640 × 480 pixels with a focal of 500 px.
 * `outline` as `imageSurface` gives it (4·perSide points of [x, y]).
 */
export function outlineBow(outline, perSide) {
  let worst = 0;
  for (let side = 0; side < 4; side++) {
    const a = outline[side * perSide];
    const b = outline[((side + 1) * perSide) % outline.length];
    const length = Math.hypot(b[0] - a[0], b[1] - a[1]);
    if (!(length > 0)) continue;
    for (let i = 1; i < perSide; i++) {
      const p = outline[side * perSide + i];
      const off = Math.abs((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / length;
      worst = Math.max(worst, off / length);
    }
  }
  return worst;
}

/**
 * Corners of a pinhole camera's image at `depth` in front of it (world frame):
 * top-left, top-right, bottom-right, bottom-left, and the centre. For the
 * support photos, whose lens the scene does not send.
 * `k` = {width, height, fx, fy, cx, cy}; `pose` = {rotation_wxyz, translation}.
 */
export function frustumCorners(k, pose, depth) {
  const r = rotationFromWxyz(pose.rotation_wxyz);
  const centre = cameraCentre(pose);
  const corners = [
    [0, 0],
    [k.width, 0],
    [k.width, k.height],
    [0, k.height],
  ].map(([u, v]) => {
    const d = transposeTimes(r, [((u - k.cx) / k.fx) * depth, ((v - k.cy) / k.fy) * depth, depth]);
    return [d[0] + centre[0], d[1] + centre[1], d[2] + centre[2]];
  });
  return { centre, corners };
}
