// The browser's position as a submission's hint (`node --test test/` from web/).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { HINT_MIN_RADIUS_M, hintFromPosition, hintRadius, metresWords, positionErrorWords } from '../src/position.js';

test('the radius is three times the accuracy, at least 50 m, 200 m when unknown', () => {
  assert.equal(hintRadius(30), 90);
  assert.equal(hintRadius(5), HINT_MIN_RADIUS_M);
  assert.equal(hintRadius(12.2), 50);
  assert.equal(hintRadius(20.1), 61);
  assert.equal(hintRadius(1500), 4500);
  for (const none of [undefined, null, NaN, 0, -3, Infinity]) assert.equal(hintRadius(none), 200, String(none));
});

test('a position becomes the three submission fields, or nothing', () => {
  assert.deepEqual(hintFromPosition({ latitude: 43.7, longitude: 10.4, accuracy: 30 }), {
    hint_latitude: 43.7,
    hint_longitude: 10.4,
    hint_radius_m: 90,
  });
  assert.equal(hintFromPosition(null), null);
  assert.equal(hintFromPosition({ latitude: NaN, longitude: 1, accuracy: 3 }), null);
  assert.equal(hintFromPosition({ latitude: 91, longitude: 1, accuracy: 3 }), null);
  assert.equal(hintFromPosition({ latitude: 1, longitude: -181, accuracy: 3 }), null);
  assert.equal(hintFromPosition({ latitude: -90, longitude: 180 }).hint_radius_m, 200);
});

test('why there is no position, and distances, in words', () => {
  assert.match(positionErrorWords({ code: 1, message: 'User denied Geolocation' }), /not allowed/);
  assert.match(positionErrorWords({ code: 3 }), /too long/);
  assert.equal(positionErrorWords({ message: 'odd' }), 'odd');
  assert.equal(metresWords(30.4), 'about 30 m');
  assert.equal(metresWords(1500), 'about 1.5 km');
  assert.equal(metresWords(25_000), 'about 25 km');
});
