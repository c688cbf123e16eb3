// The GAIL web page: upload a photo, follow its localization stage by stage,
// see the result (overlay, camera, validation or the reason for a refusal) and
// the location in 3D. Talks only to this server's /v1 API.
import { intrinsicsOf, viewDirection } from './camera.js';
import { accuracyWords, cameraModelRows, deg, fmt } from './camera_words.js';
import { hintFromPosition, metresWords, positionErrorWords } from './position.js';
import { problemText, rejectionText } from './problem_words.js';
import { Viewer } from './viewer.js';

const $ = (id) => document.getElementById(id);
const POLL_MS = 500;

// ------------------------------------------------------------------ API access

const keyInput = $('api-key');
keyInput.value = localStorage.getItem('gail.apiKey') || '';
keyInput.addEventListener('change', () => {
  localStorage.setItem('gail.apiKey', keyInput.value.trim());
  loadLocations();
});

class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

async function api(path, init = {}) {
  const headers = new Headers(init.headers || {});
  const key = keyInput.value.trim();
  if (key) headers.set('Authorization', `Bearer ${key}`);
  let res;
  try {
    res = await fetch(path, { ...init, headers });
  } catch (e) {
    throw new ApiError(0, { title: 'No answer from the server', detail: `the request failed (${e.message})` });
  }
  if (!res.ok && !(init.allow || []).includes(res.status)) {
    let problem = {};
    try {
      problem = await res.json();
    } catch {
      problem = { title: res.statusText };
    }
    throw new ApiError(res.status, problem);
  }
  return res;
}

const apiJson = async (path, init) => (await api(path, init)).json();
const apiBlobUrl = async (path) => URL.createObjectURL(await (await api(path)).blob());

// ------------------------------------------------------------------ wording

const STAGE_WORDS = {
  retrieval: 'finding the place (retrieval): the photo did not look enough like the photos of any location',
  reconstruction: 'reconstructing the scene (structure from motion): the photo and the similar ones could not be put together in 3D',
  calibration: 'placing the camera on the model (calibration): no camera explains enough of the matched points on the model',
  validation: 'checking the camera (validation): the model seen from the camera found does not agree with what the photo shows',
};

function showError(err, context) {
  const box = $('error');
  const { head, detail, status, code } = problemText(err);
  box.replaceChildren();
  const p = document.createElement('p');
  p.className = 'error-head';
  p.textContent = context ? `${context}: ${head}` : head;
  box.append(p);
  if (detail) {
    const d = document.createElement('p');
    d.textContent = `Server said: ${detail}`;
    box.append(d);
  }
  if (status) {
    const s = document.createElement('p');
    s.className = 'hint';
    s.textContent = `HTTP ${status}${code ? ` · ${code}` : ''}`;
    box.append(s);
  }
  box.dataset.code = code || '';
  box.hidden = false;
}

// ------------------------------------------------------------------ pages

function route() {
  const locations = location.hash === '#/locations';
  $('page-localize').hidden = locations;
  $('page-locations').hidden = !locations;
  for (const [id, current] of [['nav-localize', !locations], ['nav-locations', locations]]) {
    if (current) $(id).setAttribute('aria-current', 'page');
    else $(id).removeAttribute('aria-current');
  }
  return locations;
}

window.addEventListener('hashchange', () => {
  const locations = route();
  $(locations ? 'h-locations' : 'h-localize').focus();
  if (locations) renderLocations();
});

// ------------------------------------------------------------------ server state

let locationsCache = [];
const scenes = new Map();

async function loadReadiness() {
  const banner = $('server-banner');
  try {
    const r = await (await api('/readyz', { allow: [503] })).json();
    window.gail.pipeline = !!r.pipeline;
    if (!r.pipeline) {
      banner.textContent =
        'This server cannot localize photos yet (no localization pipeline is installed): you can look at its locations, and a photo you send will be refused.';
      banner.hidden = false;
    } else if (!r.database) {
      banner.textContent = 'The server cannot reach its database: photos cannot be localized right now.';
      banner.hidden = false;
    } else {
      banner.hidden = true;
    }
  } catch {
    banner.textContent = 'The server does not answer its readiness check.';
    banner.hidden = false;
  }
}

async function loadLocations() {
  const status = $('locations-status');
  try {
    locationsCache = (await apiJson('/v1/locations')).items;
  } catch (e) {
    locationsCache = [];
    status.textContent = `Cannot list the locations: ${problemText(e).head}`;
    return;
  }
  const select = $('location');
  const chosen = select.value;
  select.replaceChildren(new Option('Let the service find it', ''));
  for (const l of locationsCache) select.append(new Option(l.name, l.name));
  if (locationsCache.some((l) => l.name === chosen)) select.value = chosen;
  status.textContent = locationsCache.length
    ? `${locationsCache.length} location${locationsCache.length > 1 ? 's' : ''}.`
    : 'No location is loaded on this server.';
  if (!$('page-locations').hidden) renderLocations();
}

async function sceneOf(name) {
  if (!scenes.has(name)) {
    scenes.set(
      name,
      apiJson(`/v1/locations/${encodeURIComponent(name)}/scene`).catch((e) => {
        scenes.delete(name);
        throw e;
      }),
    );
  }
  return scenes.get(name);
}

// ------------------------------------------------------------------ locations page

let locationsRendered = '';

async function renderLocations() {
  const key = JSON.stringify(locationsCache);
  if (key === locationsRendered) return;
  locationsRendered = key;
  const list = $('locations-list');
  list.replaceChildren();
  for (const l of locationsCache) {
    const li = document.createElement('li');
    li.className = 'card';
    const img = document.createElement('img');
    img.alt = `A photo of ${l.name}`;
    img.width = 320;
    img.height = 240;
    img.className = 'thumb';
    const h = document.createElement('h2');
    h.textContent = l.name;
    const dl = document.createElement('dl');
    const add = (k, v) => {
      const dt = document.createElement('dt');
      dt.textContent = k;
      const dd = document.createElement('dd');
      dd.textContent = v;
      dl.append(dt, dd);
      return dd;
    };
    add('Photos', String(l.photos));
    const mesh = add('Mesh', l.triangles != null ? `${l.triangles.toLocaleString('en')} triangles` : '…');
    add('Units', l.units === 'm' ? 'metres' : 'model units (not metric)');
    add('Ready to localize', l.ready ? 'yes' : 'no');
    if (l.geo_referenced) add('Geo-referenced', 'yes');
    const view = document.createElement('button');
    view.type = 'button';
    view.textContent = `Localize a photo at ${l.name}`;
    view.addEventListener('click', () => {
      $('location').value = l.name;
      location.hash = '#/';
      showLocation(l.name);
      $('photo').focus();
    });
    li.append(img, h, dl, view);
    list.append(li);
    // Thumbnails and mesh sizes one location at a time: the first request of
    // each makes the server read and decimate that location's mesh.
    try {
      const s = await sceneOf(l.name);
      const shown = s.mesh.display_triangles;
      mesh.textContent =
        `${s.mesh.triangles.toLocaleString('en')} triangles` +
        (shown !== s.mesh.triangles ? ` (${shown.toLocaleString('en')} in 3D)` : '');
      img.src = await apiBlobUrl(`/v1/locations/${encodeURIComponent(l.name)}/thumbnail.jpg`);
    } catch (e) {
      if (mesh.textContent === '…') mesh.textContent = 'unavailable';
      img.alt = `No photo of ${l.name} (${problemText(e).head})`;
    }
  }
}

// ------------------------------------------------------------------ 3D view

let viewer = null;
let shownLocation = null;

async function showLocation(name) {
  if (!name) return;
  const section = $('view3d');
  section.hidden = false;
  $('view3d-name').textContent = name;
  if (!viewer) viewer = new Viewer($('viewer'));
  window.gail.viewer = viewer;
  if (shownLocation === name) return;
  shownLocation = name;
  const status = $('view3d-status');
  status.textContent = `Loading the model of ${name}…`;
  try {
    const [scene, ply] = await Promise.all([
      sceneOf(name),
      api(`/v1/locations/${encodeURIComponent(name)}/mesh.ply`).then((r) => r.arrayBuffer()),
    ]);
    if (shownLocation !== name) return;
    viewer.show(scene, ply);
    status.textContent = `${name}: ${scene.mesh.display_triangles.toLocaleString('en')} triangles, ${scene.cameras.length} photo cameras (blue).`;
    $('viewer').setAttribute(
      'aria-label',
      `3D view of ${name}: the model and the cameras of its ${scene.cameras.length} photos`,
    );
    window.gail.viewReady = true;
  } catch (e) {
    shownLocation = null;
    status.textContent = `Cannot show the model of ${name}: ${problemText(e).head}`;
  }
}

$('location').addEventListener('change', (e) => showLocation(e.target.value));

// ------------------------------------------------------------------ upload

const photoInput = $('photo');
let photoUrl = null;

// Photo types the service reads (it sniffs the bytes; this only picks files).
// Some systems give a HEIC file no type at all, hence the extensions.
const PHOTO_EXTENSIONS = /\.(jpe?g|png|webp|heic|heif|avif)$/i;
const isPhoto = (f) => f.type.startsWith('image/') || PHOTO_EXTENSIONS.test(f.name || '');

function setPhoto(file) {
  if (photoUrl) URL.revokeObjectURL(photoUrl);
  photoUrl = file ? URL.createObjectURL(file) : null;
  const preview = $('photo-preview');
  preview.hidden = !file;
  // Browsers that cannot show HEIC still upload it: no preview then.
  preview.onerror = () => { preview.hidden = true; };
  if (file) preview.src = photoUrl;
}

photoInput.addEventListener('change', () => setPhoto(photoInput.files[0]));

const drop = $('drop-zone');
for (const ev of ['dragenter', 'dragover']) {
  drop.addEventListener(ev, (e) => {
    e.preventDefault();
    drop.classList.add('dragging');
  });
}
for (const ev of ['dragleave', 'drop']) drop.addEventListener(ev, () => drop.classList.remove('dragging'));
drop.addEventListener('drop', (e) => {
  e.preventDefault();
  const file = [...(e.dataTransfer?.files || [])].find(isPhoto);
  if (!file) return;
  const dt = new DataTransfer();
  dt.items.add(file);
  photoInput.files = dt.files;
  setPhoto(file);
});

let polling = 0;

function setStage(state, stage) {
  for (const li of $('stages').children) {
    li.classList.remove('current', 'done');
    li.removeAttribute('aria-current');
  }
  const order = ['queued', 'retrieval', 'reconstruction', 'calibration', 'validation'];
  const at = state === 'queued' ? 0 : order.indexOf(stage || 'retrieval');
  [...$('stages').children].forEach((li, i) => {
    if (i < at || state === 'done') li.classList.add('done');
    else if (i === at) {
      li.classList.add('current');
      li.setAttribute('aria-current', 'step');
    }
  });
}

// ------------------------------------------------------------------ position hint

// "Use my position": the browser's position is asked for when the box is ticked (the
// permission prompt follows the person's own click) and again, afresh (no cached
// position: the device may have moved since), at each upload. The
// upload never waits for it longer than POSITION_WAIT_MS, and goes without a hint
// when the browser gives none (refused, unavailable, too slow).
const POSITION_WAIT_MS = 5000;
const usePosition = $('use-position');
let positionRequest = null;

function setPositionStatus(text) {
  $('position-status').textContent = text;
}

function requestPosition() {
  if (!('geolocation' in navigator)) {
    setPositionStatus('This browser cannot tell where it is: photos are sent without a position.');
    positionRequest = Promise.resolve(null);
    return positionRequest;
  }
  setPositionStatus('Asking the browser where this device is…');
  const request = new Promise((resolve) => {
    navigator.geolocation.getCurrentPosition(
      (pos) => {
        const hint = hintFromPosition(pos.coords);
        if (request === positionRequest) {
          setPositionStatus(
            hint
              ? `Position found (accurate to ${metresWords(pos.coords.accuracy || hint.hint_radius_m)}): locations within ${metresWords(hint.hint_radius_m)} of it are searched.`
              : 'The browser gave no usable position: photos are sent without one.',
          );
        }
        resolve(hint);
      },
      (err) => {
        if (request === positionRequest) {
          setPositionStatus(`No position (${positionErrorWords(err)}): photos are sent without one, and every location is searched.`);
        }
        resolve(null);
      },
      { enableHighAccuracy: true, timeout: 15000, maximumAge: 0 },
    );
  });
  positionRequest = request;
  return request;
}

usePosition.addEventListener('change', () => {
  if (usePosition.checked) requestPosition();
  else {
    positionRequest = null;
    setPositionStatus('');
  }
});

/** The hint to send with an upload (null: none), waiting POSITION_WAIT_MS at most. */
async function positionHint() {
  if (!usePosition.checked) return null;
  const wait = new Promise((resolve) => setTimeout(() => resolve(undefined), POSITION_WAIT_MS));
  const hint = await Promise.race([requestPosition(), wait]);
  if (hint === undefined) {
    setPositionStatus('The browser is still looking for its position: this photo is sent without it.');
    return null;
  }
  return hint;
}

$('upload-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const file = photoInput.files[0];
  $('error').hidden = true;
  $('result').hidden = true;
  if (!file) {
    showError({ status: 0, problem: { title: 'Choose a photo first.' }, message: '' });
    photoInput.focus();
    return;
  }
  const form = new FormData();
  form.append('image', file, file.name || 'photo.jpg');
  const loc = $('location').value;
  if (loc) form.append('location', loc);
  const focal = $('focal').value.trim();
  if (focal) form.append('focal_px', focal);
  const submit = $('submit');
  submit.disabled = true;
  const hint = await positionHint();
  window.gail.hint = hint;
  if (hint) for (const [k, v] of Object.entries(hint)) form.append(k, String(v));
  $('progress').hidden = false;
  setStage('queued');
  $('status').textContent = 'Sending the photo…';
  if (loc) showLocation(loc);
  const run = ++polling;
  try {
    const job = await apiJson('/v1/localizations', { method: 'POST', body: form });
    window.gail.jobId = job.id;
    await follow(job, run, file);
  } catch (e) {
    let err = e;
    // A server without a pipeline may answer before the upload is complete and
    // close the connection: the browser then reports no answer at all.
    if (err.status === 0 && window.gail.pipeline === false) {
      err = new ApiError(503, {
        type: 'urn:gail:problem:pipeline-unavailable',
        detail: `the upload was cut off (${err.message}); the server says it has no localization pipeline`,
      });
    }
    $('progress').hidden = true;
    showError(err, 'The photo was not localized');
    window.gail.outcome = 'error';
  } finally {
    submit.disabled = false;
  }
});

async function follow(job, run, file) {
  for (;;) {
    if (run !== polling) return;
    if (job.state === 'queued' || job.state === 'running') {
      setStage(job.state, job.stage);
      const step = job.state === 'queued' ? 'Waiting in the queue…' : `Working: ${job.stage || 'starting'}…`;
      $('status').textContent = step;
      await new Promise((r) => setTimeout(r, POLL_MS));
      job = await apiJson(`/v1/localizations/${job.id}`);
      continue;
    }
    if (job.state === 'done' && job.result) {
      setStage('done');
      $('status').textContent = 'Finished.';
      await showResult(job, file);
      return;
    }
    $('progress').hidden = true;
    const words = job.state === 'cancelled' ? 'The job was cancelled.' : 'The server failed to localize this photo.';
    showError({ status: 0, problem: { title: words, detail: job.error || '' }, message: job.error || '' });
    window.gail.outcome = 'error';
    return;
  }
}

// ------------------------------------------------------------------ result

function figures(dl, rows) {
  dl.replaceChildren();
  for (const [k, v] of rows) {
    const dt = document.createElement('dt');
    dt.textContent = k;
    const dd = document.createElement('dd');
    dd.textContent = v;
    dl.append(dt, dd);
  }
}

/** Compass-like heading of a viewing direction about `up`: 0° along the frame's +y (north in an east-north-up frame), clockwise seen from above. */
function headingAndTilt(dir, up) {
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const sub = (a, b, s) => [a[0] - s * b[0], a[1] - s * b[1], a[2] - s * b[2]];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.hypot(...a);
  const tilt = deg(Math.asin(Math.max(-1, Math.min(1, dot(dir, up) / (norm(dir) * norm(up) || 1)))));
  let north = sub([0, 1, 0], up, dot([0, 1, 0], up));
  if (norm(north) < 1e-6) north = sub([1, 0, 0], up, dot([1, 0, 0], up));
  const east = cross(north, up);
  const flat = sub(dir, up, dot(dir, up));
  const heading = (deg(Math.atan2(dot(flat, east) / norm(east), dot(flat, north) / norm(north))) + 360) % 360;
  return { heading, tilt };
}

async function showResult(job, file) {
  const r = job.result;
  const section = $('result');
  section.hidden = false;
  const accepted = r.status === 'accepted';
  const place = r.location || job.location;
  const verdict = $('verdict');
  verdict.className = `verdict ${accepted ? 'accepted' : 'rejected'}`;
  if (accepted) {
    verdict.textContent = `Found: this photo was taken at ${place}, and the camera passed the geometric check.`;
  } else {
    verdict.textContent = rejectionText(r, STAGE_WORDS);
  }
  window.gail.outcome = r.status;

  // Overlay: the server's rendering under the user's own photo, blended by the slider.
  const block = $('overlay-block');
  block.hidden = true;
  if (accepted && job.links && job.links.overlay) {
    try {
      $('overlay-model').src = await apiBlobUrl(job.links.overlay);
      $('overlay-photo').src = photoUrl || URL.createObjectURL(file);
      block.hidden = false;
    } catch (e) {
      const p = document.createElement('p');
      p.className = 'hint';
      p.textContent = `No overlay image: ${problemText(e).head}`;
      block.replaceWith(p);
    }
  }

  const cam = r.camera;
  $('camera-block').hidden = !cam;
  if (cam) {
    let scene = null;
    try {
      scene = place ? await sceneOf(place) : null;
    } catch {
      scene = null;
    }
    const units = scene && scene.units === 'm' ? 'm' : 'model units';
    const up = scene ? scene.up : [0, 0, 1];
    const { heading, tilt } = headingAndTilt(viewDirection(cam.cam_from_world), up);
    const diag = Math.hypot(cam.width, cam.height);
    const m = intrinsicsOf(cam);
    const rows = [
      ['Position', `x ${fmt(cam.position[0])}, y ${fmt(cam.position[1])}, z ${fmt(cam.position[2])} (${units})`],
      ['Heading', `${fmt(heading, 1)}° (0° = the model's +y axis${scene && scene.up_source === 'location' ? '' : ', up guessed from the photos'})`],
      ['Tilt', `${fmt(tilt, 1)}° ${tilt >= 0 ? 'up' : 'down'}`],
      ...(accuracyWords(r.quality, scene && scene.units) ? [['Accuracy', accuracyWords(r.quality, scene && scene.units)]] : []),
      ...cameraModelRows(cam, m, diag),
      ['Image size', `${cam.width} × ${cam.height} px`],
    ];
    if (r.geopose) {
      const g = r.geopose.position;
      rows.splice(1, 0, ['Latitude, longitude', `${g.lat.toFixed(6)}°, ${g.lon.toFixed(6)}°, height ${fmt(g.h, 1)} m`]);
    }
    figures($('camera-figures'), rows);
  }
  const v = r.validation;
  $('validation-block').hidden = !v;
  if (v) {
    figures($('validation-figures'), [
      ['Outline mismatch (E_XOR)', fmt(v.e_xor, 3)],
      ['Depth mismatch (E_SSD)', fmt(v.e_ssd, 4)],
      ['Check', v.passed ? 'passed' : 'failed'],
    ]);
  }
  const t = r.timings_ms;
  $('timings-block').hidden = !t;
  if (t) {
    figures(
      $('timings'),
      ['retrieval', 'reconstruction', 'calibration', 'validation', 'total'].map((k) => [
        k[0].toUpperCase() + k.slice(1),
        `${t[k] ?? 0} ms`,
      ]),
    );
  }
  $('h-result').focus();

  if (place) {
    await showLocation(place);
    if (viewer && cam && viewer.site) {
      await viewer.setQuery(cam, photoUrl || URL.createObjectURL(file));
      window.gail.queryDrawn = true;
    }
  }
}

$('opacity').addEventListener('input', (e) => {
  const v = Number(e.target.value);
  $('overlay-photo').style.opacity = String(v / 100);
  $('opacity-value').textContent = `${v} %`;
});

// ------------------------------------------------------------------ start

window.gail = { pipeline: null, outcome: null, viewReady: false, queryDrawn: false, viewer: null, hint: null };
route();
loadReadiness();
loadLocations().then(() => {
  if (!$('page-locations').hidden) renderLocations();
});
