// The web page in a real browser (called by run.sh, which starts the server).
// Checks, in order: the page loads without script errors and every control has
// a label; a query photo is uploaded to the chosen location; the outcome shows
// (with a pipeline: the result — overlay, camera figures, validation — or the
// rejection in words; without one: the 503 explained); the 3D view draws the
// mesh and frusta and answers the keyboard; the locations page shows counts and
// a thumbnail; a 360 px phone screen does not scroll sideways. Screenshots go to
// --out. The last line is "web e2e: N passed, M failed".
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';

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
    assert(accept === 'image/*', `accept=${accept}`);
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
    for (const w of ['Position', 'Heading', 'Focal length', 'Focal length from']) assert(cam.includes(w), `no ${w} in ${cam}`);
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
