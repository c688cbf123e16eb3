// The page's words for the server's problem documents and for rejections that are
// the server's state, not the photo's (`node --test test/` from web/).
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { PROBLEM_WORDS, problemText, rejectionText } from '../src/problem_words.js';

const problem = (status, code, detail) => ({
  status,
  message: detail,
  problem: { type: `urn:gail:problem:${code}`, code, title: 'Service unavailable', status, detail },
});

test('a location no server holds now is said in words, with the server\'s detail', () => {
  const t = problemText(problem(503, 'location-unavailable', 'no live node holds the location "plaza" loaded now'));
  assert.equal(t.code, 'location-unavailable');
  assert.equal(t.status, 503);
  assert.match(t.head, /no server holds it loaded right now/);
  assert.match(t.head, /Try again in a minute/);
  assert.match(t.detail, /plaza/);
});

test('a server with no location loaded is said in words', () => {
  const t = problemText(problem(503, 'no-location-loaded', 'no live node holds any location loaded now'));
  assert.equal(t.code, 'no-location-loaded');
  assert.match(t.head, /no location loaded yet/);
  assert.notEqual(t.head, 'Service unavailable');
  assert.equal(t.detail, 'no live node holds any location loaded now');
});

test('every 503 and 429 code the submission route answers has words', () => {
  // The codes are read from the Rust handler, so a new one without words fails here.
  const src = readFileSync(new URL('../../src/service/routes/localizations.rs', import.meta.url), 'utf8');
  const codes = new Set();
  for (const m of src.matchAll(/Problem::unavailable\(\s*"([a-z-]+)"/g)) codes.add(m[1]);
  for (const m of src.matchAll(/TOO_MANY_REQUESTS,\s*"([a-z-]+)"/g)) codes.add(m[1]);
  for (const code of ['location-unavailable', 'no-location-loaded', 'queue-full', 'too-many-jobs']) {
    assert.ok(codes.has(code), `${code} is still answered by the handler`);
  }
  for (const code of codes) assert.ok(PROBLEM_WORDS[code], `words for ${code}`);
});

test('an unknown code falls back to the server\'s title and detail', () => {
  const t = problemText(problem(422, 'some-new-code', 'why'));
  assert.equal(t.head, 'Service unavailable');
  assert.equal(t.detail, 'why');
  assert.equal(problemText({ status: 401, problem: {}, message: '' }).head, PROBLEM_WORDS.unauthorized);
});

test('a rejection for want of a loaded location does not blame the photo', () => {
  const stages = { retrieval: 'finding the place (retrieval)' };
  const none = rejectionText({ status: 'rejected', stage: 'retrieval', code: 'no-location-loaded', reason: 'no location is loaded' }, stages);
  assert.match(none, /held no location/);
  assert.doesNotMatch(none, /finding the place/);
  const photo = rejectionText({ status: 'rejected', stage: 'retrieval', code: 'too-few-features', reason: 'blank' }, stages);
  assert.equal(photo, 'Not localized. It was refused while finding the place (retrieval). Reason: blank.');
});

test('a rejection because of the position hint says so, and how to search without it', () => {
  const stages = { retrieval: 'finding the place (retrieval)', validation: 'checking the camera (validation)' };
  const near = rejectionText({ status: 'rejected', stage: 'retrieval', code: 'no-location-near-hint', reason: 'no geo-referenced location lies within 90 m' }, stages);
  assert.match(near, /near the position sent with the photo/);
  assert.match(near, /Untick “Use my position”/);
  assert.doesNotMatch(near, /finding the place/);
  const far = rejectionText({ status: 'rejected', stage: 'validation', code: 'far-from-hint', reason: 'the camera stands 400 m from the hint' }, stages);
  assert.match(far, /farther from the position/);
  assert.match(problemText(problem(400, 'invalid-hint', 'the hint\'s radius 0 m is not a positive number of metres')).head, /position sent with the photo/);
});
