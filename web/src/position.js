// The browser's position as a submission's hint (issue 21): `hint_latitude`,
// `hint_longitude` and `hint_radius_m` (pure: node tests it).

// The radius is the reported accuracy times this, at least HINT_MIN_RADIUS_M, as the
// server does for a photo's EXIF GPS position: a phone's stated accuracy is often
// optimistic among buildings, and a radius too tight refuses the right camera, while a
// wide one only leaves out locations farther away.
export const HINT_ACCURACY_FACTOR = 3;
export const HINT_MIN_RADIUS_M = 50;
// The radius when the browser states no accuracy.
export const HINT_UNKNOWN_ACCURACY_RADIUS_M = 200;

/** The hint's radius in metres for a position of `accuracy` metres (68–95 %). */
export function hintRadius(accuracy) {
  if (!Number.isFinite(accuracy) || accuracy <= 0) return HINT_UNKNOWN_ACCURACY_RADIUS_M;
  return Math.ceil(Math.max(HINT_ACCURACY_FACTOR * accuracy, HINT_MIN_RADIUS_M));
}

/**
 * The submission fields of a `GeolocationCoordinates`-like `coords`
 * ({ latitude, longitude, accuracy }), or null when it is no position on the Earth.
 */
export function hintFromPosition(coords) {
  if (!coords) return null;
  const { latitude, longitude, accuracy } = coords;
  if (!Number.isFinite(latitude) || !Number.isFinite(longitude)) return null;
  if (Math.abs(latitude) > 90 || Math.abs(longitude) > 180) return null;
  return {
    hint_latitude: latitude,
    hint_longitude: longitude,
    hint_radius_m: hintRadius(accuracy),
  };
}

/** Why the browser gave no position (a `GeolocationPositionError`), in words. */
export function positionErrorWords(err) {
  switch (err && err.code) {
    case 1:
      return 'the browser was not allowed to tell it';
    case 2:
      return 'the browser could not find it';
    case 3:
      return 'the browser took too long to find it';
    default:
      return (err && err.message) || 'the browser gave none';
  }
}

/** A distance in metres in words: "about 30 m", "about 1.5 km". */
export function metresWords(m) {
  if (m >= 10_000) return `about ${Math.round(m / 1000)} km`;
  if (m >= 1000) return `about ${(m / 1000).toFixed(1)} km`;
  return `about ${Math.round(m)} m`;
}
