// The web page in a real browser (called by run.sh, which starts the server).
// Checks, in order: the page loads without script errors and every control has
// a label; a query photo is uploaded to the chosen location; the outcome shows
// (with a pipeline: the result — overlay, camera figures, validation — or the
// rejection in words; without one: the 503 explained); the 3D view draws the
// mesh and frusta and answers the keyboard; the photo is drawn through the
// camera's lens (its own, then a strong barrel one put on the same camera);
// the same photo with barrel distortion (k1 = −0.15, made here) is localized
// with its lens and drawn through it; "Use my position" sends the browser's
// position as a hint (right: accepted; 10 km away: refused at once, in words) and
// a browser that gives no position does not hold up the upload; the locations
// page shows counts and a thumbnail; a 360 px phone screen does not scroll sideways. Screenshots go to
// --out. The last line is "web e2e: N passed, M failed".
import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';
import { imageSurface, intrinsicsOf, outlineBow } from '../src/camera.js';
import { decodePng, distortPhoto, encodePng } from './lens.mjs';

const { values: args } = parseArgs({
  options: {
    base: { type: 'string' },
    photo: { type: 'string' },
    'location-dir': { type: 'string' },
    out: { type: 'string' },
    chromium: { type: 'string', default: '/usr/bin/chromium' },
  },
});
const requirePipeline = process.env.GAIL_E2E_REQUIRE_PIPELINE === '1';
const requireAccepted = process.env.GAIL_E2E_REQUIRE_ACCEPTED === '1';
const meta = JSON.parse(readFileSync(join(args['location-dir'], 'location.json'), 'utf8'));
const name = meta.name;
const TIMEOUT = 90_000;

let passed = 0;
let failed = 0;
async function check(what, fn) {
  const t0 = Date.now();
  try {
    await fn();
    passed++;
    console.log(`ok   ${what} (${Date.now() - t0} ms)`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${what}: ${e.message}`);
  }
}
function assert(cond, message) {
  if (!cond) throw new Error(message);
}

const browser = await chromium.launch({
  executablePath: args.chromium,
  headless: true,
  // WebGL without a GPU: chromium's software rasteriser (SwiftShader).
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const errors = [];
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of (503|404)/.test(m.text())) errors.push(`console: ${m.text()}`);
  });
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('request', (r) => {
    if (!r.url().startsWith(args.base) && !r.url().startsWith('blob:') && !r.url().startsWith('data:')) {
      errors.push(`request outside the server: ${r.url()}`);
    }
  });

  let pipeline = null;
  await check('the page loads, lists the location, labels every control', async () => {
    await page.goto(`${args.base}/`);
    await page.waitForFunction(() => window.gail && window.gail.pipeline !== null, null, { timeout: TIMEOUT });
    pipeline = await page.evaluate(() => window.gail.pipeline);
    await page.waitForSelector(`#location option[value="${name}"]`, { state: 'attached', timeout: TIMEOUT });
    const unlabelled = await page.evaluate(() =>
      [...document.querySelectorAll('input, select')].filter((e) => !e.labels || e.labels.length === 0).map((e) => e.id),
    );
    assert(unlabelled.length === 0, `controls without a label: ${unlabelled}`);
    const accept = await page.getAttribute('#photo', 'accept');
    // Any image a phone sends, and HEIC/HEIF/AVIF/WebP by extension where
    // the browser does not map them to image/* (issue 23).
    assert(accept === 'image/*,.heic,.heif,.avif,.webp', `accept=${accept}`);
    assert((await page.getAttribute('#photo', 'capture')) !== null, 'no capture attribute');
    console.log(`     server pipeline: ${pipeline ? 'yes' : 'no (CatalogOnly)'}`);
    assert(pipeline || !requirePipeline, 'GAIL_E2E_REQUIRE_PIPELINE=1 but /readyz says pipeline: false');
  });

  await check('a query photo is uploaded and its outcome shown', async () => {
    await page.selectOption('#location', name);
    await page.setInputFiles('#photo', args.photo);
    await page.waitForSelector('#photo-preview:not([hidden])');
    await page.click('#submit');
    await page.waitForFunction(() => window.gail.outcome, null, { timeout: TIMEOUT });
    const outcome = await page.evaluate(() => window.gail.outcome);
    console.log(`     outcome: ${outcome}`);
    if (!pipeline) {
      assert(outcome === 'error', `outcome ${outcome} from a server without a pipeline`);
      const text = await page.textContent('#error');
      assert(/cannot localize photos yet/.test(text), `error text: ${text}`);
      assert((await page.getAttribute('#error', 'data-code')) === 'pipeline-unavailable', 'not the pipeline problem');
      assert(/503/.test(text), `no status in: ${text}`);
      return;
    }
    assert(outcome === 'accepted' || outcome === 'rejected', `outcome ${outcome}: ${await page.textContent('#error')}`);
    const verdict = await page.textContent('#verdict');
    if (outcome === 'rejected') {
      assert(!requireAccepted, `GAIL_E2E_REQUIRE_ACCEPTED=1 but rejected: ${verdict}`);
      assert(/Not localized\. It was refused while/.test(verdict), `verdict: ${verdict}`);
      return;
    }
    assert(/^Found: /.test(verdict), `verdict: ${verdict}`);
    await page.waitForSelector('#overlay-block:not([hidden])', { timeout: TIMEOUT });
    const overlay = await page.evaluate(() => document.getElementById('overlay-model').naturalWidth);
    assert(overlay > 0, 'the overlay image is empty');
    await page.fill('#opacity', '80');
    assert((await page.textContent('#opacity-value')) === '80 %', 'the slider does not answer');
    const cam = await page.textContent('#camera-figures');
    for (const w of ['Position', 'Accuracy', 'Heading', 'Focal length', 'Focal length from', 'Principal point', 'Principal point from', 'Lens distortion', 'Lens distortion from']) {
      assert(cam.includes(w), `no ${w} in ${cam}`);
    }
    const figure = (name) =>
      page.evaluate((n) => [...document.querySelectorAll('#camera-figures dt')].find((d) => d.textContent === n)?.nextElementSibling.textContent, name);
    for (const w of ['Accuracy', 'Principal point', 'Lens distortion', 'Lens distortion from']) console.log(`     ${w}: ${await figure(w)}`);
    // The synthetic site is metric: "within about 4 cm and 0.31° …".
    assert(/^within about [0-9.]+ (mm|cm|m) and /.test(await figure('Accuracy')), `accuracy: ${await figure('Accuracy')}`);
    const val = await page.textContent('#validation-figures');
    assert(/E_XOR/.test(val), `validation: ${val}`);
    await page.waitForFunction(() => window.gail.queryDrawn, null, { timeout: TIMEOUT });
  });

  await check('the 3D view draws the mesh and the cameras, and answers the keyboard', async () => {
    await page.waitForFunction(() => window.gail.viewReady, null, { timeout: TIMEOUT });
    const stats = await page.evaluate(() => ({ ...window.gail.viewer.stats }));
    assert(stats.meshTriangles > 100, `mesh of ${stats.meshTriangles} triangles`);
    assert(stats.frusta === meta.photos.length, `${stats.frusta} frusta for ${meta.photos.length} photos`);
    const drawn = await page.evaluate(() => window.gail.viewer.drawnFraction());
    console.log(`     canvas drawn: ${(drawn * 100).toFixed(1)} % of pixels`);
    assert(drawn > 0.05, `the canvas is blank (${drawn})`);
    await page.focus('#viewer');
    const before = await page.evaluate(() => window.gail.viewer.camera.position.toArray());
    await page.keyboard.press('ArrowLeft');
    await page.keyboard.press('+');
    const after = await page.evaluate(() => window.gail.viewer.camera.position.toArray());
    assert(before.some((v, i) => Math.abs(v - after[i]) > 1e-6), 'the keyboard did not move the view');
    await page.keyboard.press('0');
    await page.screenshot({ path: join(args.out, 'screenshot.png'), fullPage: true });
  });

  if (await page.evaluate(() => window.gail.queryDrawn)) {
    await check('the photo is drawn through its camera\'s lens, and through a barrel lens put on it', async () => {
      const job = await page.evaluate(async (id) => (await fetch(`/v1/localizations/${id}`)).json(), await page.evaluate(() => window.gail.jobId));
      const cam = job.result.camera;
      assert(cam.intrinsics, 'the result has no intrinsics');
      // The page's drawing against the same maths run here, for the real camera and for a lensed copy.
      const expect = (c) => {
        const s = imageSurface(intrinsicsOf(c), c.cam_from_world, 1, 16);
        return { vertices: s.points.length, outline: s.outline.length, unresolved: s.unresolved, bow: outlineBow(s.outlineNormalised, 16) };
      };
      const drawnGrid = () => page.evaluate(() => window.gail.viewer.stats.queryGrid);
      const own = await drawnGrid();
      const want = expect(cam);
      assert(own.vertices === 289 && own.outline === 64 && own.unresolved === 0, `grid ${JSON.stringify(own)}`);
      assert(Math.abs(own.bow - want.bow) < 1e-9, `bow ${own.bow}, expected ${want.bow}`);
      const lensed = { ...cam, intrinsics: { ...cam.intrinsics, k1: -0.12, k2: 0.03 } };
      await page.evaluate(async (c) => {
        await window.gail.viewer.setQuery(c, document.getElementById('photo-preview').src);
        window.gail.viewer.lookThroughQuery(c);
      }, lensed);
      const bent = await drawnGrid();
      const wantBent = expect(lensed);
      console.log(`     outline bow: own lens ${(own.bow * 100).toFixed(2)} %, with k1 = -0.12, k2 = 0.03 ${(bent.bow * 100).toFixed(2)} %`);
      assert(bent.unresolved === 0 && Math.abs(bent.bow - wantBent.bow) < 1e-9 && bent.bow > 0.005, `grid ${JSON.stringify(bent)}, expected ${JSON.stringify(wantBent)}`);
      const drawn = await page.evaluate(() => window.gail.viewer.drawnFraction());
      assert(drawn > 0.05, `the canvas is blank (${drawn})`);
      await page.locator('#viewer').screenshot({ path: join(args.out, 'lens.png') });
      await page.evaluate(async (c) => {
        await window.gail.viewer.setQuery(c, document.getElementById('photo-preview').src);
        window.gail.viewer.home();
      }, cam);
      assert(Math.abs((await drawnGrid()).bow - want.bow) < 1e-9, 'the own camera was not drawn again');
    });
  }

  if (await page.evaluate(() => window.gail.queryDrawn)) {
    await check('a photo taken through a barrel lens is localized with its lens, shown and drawn through it', async () => {
      // The query's true camera, and its photo as a lens with k1 = −0.15 would have taken it.
      const queries = JSON.parse(readFileSync(join(args['location-dir'], 'queries', 'queries.json'), 'utf8'));
      const entry = queries.photos.find((q) => basename(q.image) === basename(args.photo));
      assert(entry, `${args.photo} is not in queries.json`);
      const { image } = distortPhoto(decodePng(readFileSync(args.photo)), entry.camera.intrinsics ?? entry.camera, -0.15);
      await page.evaluate(() => {
        window.gail.outcome = null;
        window.gail.queryDrawn = false;
      });
      await page.setInputFiles('#photo', { name: 'barrel.png', mimeType: 'image/png', buffer: encodePng(image) });
      await page.click('#submit');
      await page.waitForFunction(() => window.gail.outcome, null, { timeout: TIMEOUT });
      const outcome = await page.evaluate(() => window.gail.outcome);
      console.log(`     outcome: ${outcome}`);
      if (outcome !== 'accepted') {
        assert(!requireAccepted, `GAIL_E2E_REQUIRE_ACCEPTED=1 but the distorted photo was ${outcome}: ${await page.textContent('#verdict')}`);
        return;
      }
      await page.waitForFunction(() => window.gail.queryDrawn, null, { timeout: TIMEOUT });
      const job = await page.evaluate(async (id) => (await fetch(`/v1/localizations/${id}`)).json(), await page.evaluate(() => window.gail.jobId));
      const m = job.result.camera.intrinsics;
      console.log(`     lens found: k1 ${m.k1.toFixed(4)}, k2 ${m.k2.toFixed(4)} (${m.distortion_source})`);
      assert(m.distortion_source === 'calibration' && Math.abs(m.k1 + 0.15) < 0.05, `lens ${JSON.stringify(m)}`);
      const cam = await page.textContent('#camera-figures');
      assert(/Lens distortion.*barrel/.test(cam) && cam.includes('fit a lens clearly better'), `the table says ${cam}`);
      const grid = await page.evaluate(() => window.gail.viewer.stats.queryGrid);
      const c = job.result.camera;
      const s = imageSurface(intrinsicsOf(c), c.cam_from_world, 1, 16);
      const want = outlineBow(s.outlineNormalised, 16);
      console.log(`     outline bow: ${(grid.bow * 100).toFixed(2)} %`);
      assert(grid.unresolved === 0 && Math.abs(grid.bow - want) < 1e-9 && grid.bow > 0.005, `grid ${JSON.stringify(grid)}, bow expected ${want}`);
      await page.evaluate((cam) => window.gail.viewer.lookThroughQuery(cam), c);
      await page.locator('#viewer').screenshot({ path: join(args.out, 'barrel.png') });
    });
  }

  await check('"Use my position" sends the browser\'s position with the photo; none given, the photo goes without', async () => {
    assert(meta.geo, 'the generated site has no geo reference (run.sh adds one)');
    // A page in a browser context of its own, which is told where it is.
    const here = { latitude: meta.geo.latitude, longitude: meta.geo.longitude, accuracy: 30 };
    const upload = async (p) => {
      await p.evaluate(() => {
        window.gail.outcome = null;
      });
      await p.click('#submit');
      await p.waitForFunction(() => window.gail.outcome, null, { timeout: TIMEOUT });
      const outcome = await p.evaluate(() => window.gail.outcome);
      const job = await p.evaluate(async (id) => (await fetch(`/v1/localizations/${id}`)).json(), await p.evaluate(() => window.gail.jobId));
      return { outcome, job };
    };
    const open = async (ctx) => {
      const p = await ctx.newPage();
      p.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
      await p.goto(`${args.base}/`);
      await p.waitForFunction(() => window.gail && window.gail.pipeline !== null, null, { timeout: TIMEOUT });
      await p.waitForSelector(`#location option[value="${name}"]`, { state: 'attached', timeout: TIMEOUT });
      await p.setInputFiles('#photo', args.photo);
      await p.waitForSelector('#photo-preview:not([hidden])');
      return p;
    };
    const located = await browser.newContext({ viewport: { width: 1280, height: 1000 }, geolocation: here, permissions: ['geolocation'] });
    try {
      const p = await open(located);
      await p.check('#use-position');
      await p.waitForFunction(() => /Position found/.test(document.getElementById('position-status').textContent), null, { timeout: TIMEOUT });
      console.log(`     ${await p.textContent('#position-status')}`);
      const { outcome, job } = await upload(p);
      console.log(`     with the right position: ${outcome}, hint ${JSON.stringify(job.hint)}`);
      assert(job.hint && job.hint.latitude === here.latitude && job.hint.longitude === here.longitude && job.hint.radius_m === 90, `hint ${JSON.stringify(job.hint)}`);
      if (pipeline) {
        assert(outcome === 'accepted' || (!requireAccepted && outcome === 'rejected'), `outcome ${outcome}: ${await p.textContent('#verdict')}`);
        if (outcome === 'accepted') assert(job.result.frame === 'geo-referenced', `frame ${job.result.frame}`);
      }
      await p.screenshot({ path: join(args.out, 'position.png'), fullPage: true });
    } finally {
      await located.close();
    }
    if (pipeline) {
      // 10 km north (a context of its own: an emulated position, once read, may be
      // served again): no location near it, refused before any feature is extracted.
      const away = await browser.newContext({
        viewport: { width: 1280, height: 1000 },
        geolocation: { ...here, latitude: here.latitude + 0.09 },
        permissions: ['geolocation'],
      });
      try {
        const p = await open(away);
        await p.check('#use-position');
        await p.waitForFunction(() => /Position found/.test(document.getElementById('position-status').textContent), null, { timeout: TIMEOUT });
        const far = await upload(p);
        console.log(`     10 km away: ${far.outcome} (${far.job.result && far.job.result.code}), hint ${JSON.stringify(far.job.hint)}, retrieval ${far.job.result && far.job.result.timings_ms.retrieval} ms`);
        assert(far.job.hint && Math.abs(far.job.hint.latitude - (here.latitude + 0.09)) < 1e-9, `hint ${JSON.stringify(far.job.hint)}`);
        assert(far.outcome === 'rejected' && far.job.result.code === 'no-location-near-hint', `outcome ${far.outcome}: ${JSON.stringify(far.job.result)}`);
        const verdict = await p.textContent('#verdict');
        assert(/near the position sent with the photo/.test(verdict) && /Untick/.test(verdict), `verdict: ${verdict}`);
      } finally {
        await away.close();
      }
    }
    // A browser that is not allowed to tell its position (no permission granted): the
    // upload goes without a hint.
    const refused = await browser.newContext({ viewport: { width: 1280, height: 1000 } });
    try {
      const p = await open(refused);
      await p.check('#use-position');
      const t0 = Date.now();
      const { outcome, job } = await upload(p);
      const status = await p.textContent('#position-status');
      console.log(`     no position: ${outcome} after ${Date.now() - t0} ms, hint ${JSON.stringify(job.hint)}; "${status}"`);
      assert(job.hint === null, `hint ${JSON.stringify(job.hint)}`);
      assert(/No position|still looking/.test(status), `status: ${status}`);
      if (pipeline) assert(outcome === 'accepted' || (!requireAccepted && outcome === 'rejected'), `outcome ${outcome}`);
    } finally {
      await refused.close();
    }
  });

  await check('the locations page shows photo count, mesh size and a thumbnail', async () => {
    await page.click('#nav-locations');
    await page.waitForSelector('#page-locations:not([hidden])');
    await page.waitForFunction(
      () => [...document.querySelectorAll('#locations-list img.thumb')].some((i) => i.complete && i.naturalWidth > 0),
      null,
      { timeout: TIMEOUT },
    );
    const card = await page.textContent('#locations-list .card');
    assert(card.includes(name), card);
    assert(card.includes(String(meta.photos.length)), `no photo count in ${card}`);
    assert(/[\d,]+ triangles/.test(card), `no mesh size in ${card}`);
    assert((await page.evaluate(() => document.activeElement.id)) === 'h-locations', 'focus did not move to the page');
    await page.screenshot({ path: join(args.out, 'locations.png'), fullPage: true });
  });

  await check('a 360 px phone screen does not scroll sideways', async () => {
    await page.setViewportSize({ width: 360, height: 740 });
    for (const hash of ['#/locations', '#/']) {
      await page.evaluate((h) => (location.hash = h), hash);
      await page.waitForTimeout(300);
      const width = await page.evaluate(() => document.documentElement.scrollWidth);
      assert(width <= 361, `${hash}: page is ${width} px wide`);
    }
    await page.screenshot({ path: join(args.out, 'phone.png'), fullPage: true });
  });

  await check('no script error, no request outside the server', async () => {
    assert(errors.length === 0, errors.join('; '));
  });
} finally {
  await browser.close();
}
console.log(`web e2e: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
