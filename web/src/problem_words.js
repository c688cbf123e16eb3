// The server's problem documents (RFC 9457, `urn:gail:problem:<code>`) in plain
// words for the page (pure: node tests it).

// Codes a person using the page can meet, and what to do about them. Others are
// shown with the server's own title and detail.
export const PROBLEM_WORDS = {
  'pipeline-unavailable': 'This server cannot localize photos yet: it has no localization pipeline, it only lists its locations.',
  'queue-full': 'The server is busy: too many photos are waiting. Try again in a minute.',
  'too-many-jobs': 'You already have many photos waiting. Wait for them to finish first.',
  'location-unavailable':
    'That location is known but no server holds it loaded right now (it is still loading, or the servers holding it are down). Try again in a minute, or choose another location.',
  'no-location-loaded':
    'The server has no location loaded yet (they are still loading, or none is configured), so there is nothing to localize the photo on. Try again in a minute.',
  'unauthorized': 'This server needs an API key: enter it under “API key” at the top.',
  'forbidden': 'This API key is not allowed to do that.',
  'invalid-hint': 'The position sent with the photo was not understood. Untick “Use my position” and send the photo again.',
};

/** The code of a problem document (`type` less its prefix), or ''. */
export function problemCode(problem) {
  if (!problem) return '';
  if (problem.type) return String(problem.type).replace('urn:gail:problem:', '');
  return problem.code ? String(problem.code) : '';
}

/**
 * What to show for a failed request `err` ({ status, problem, message }): a head in
 * words (ours for the codes above, else the server's title), the server's detail
 * where it adds something, the status and the code.
 */
export function problemText(err) {
  const code = problemCode(err.problem);
  const plain = PROBLEM_WORDS[code] || (err.status === 401 ? PROBLEM_WORDS.unauthorized : '');
  const detail = err.problem && err.problem.detail ? err.problem.detail : err.message;
  const head = plain || (err.problem && err.problem.title) || 'Something went wrong';
  return { head, detail: detail && detail !== head ? detail : '', status: err.status, code };
}

// Rejection codes of a result (`result.code`) that say nothing about the photo: the
// server had nothing to search. Shown instead of the stage's words.
export const SERVER_REJECTION_WORDS = {
  'no-location-loaded':
    'Not localized: the server held no location when it ran this photo, so there was nothing to search. Send it again once a location is loaded.',
  'location-not-loaded':
    'Not localized: the location the photo looked like was not loaded on the server that ran it. Send it again in a minute.',
  'no-location-near-hint':
    'Not localized: no location of this server placed on the map lies near the position sent with the photo (or the one in the photo itself). Untick “Use my position” to search every location.',
  'far-from-hint':
    'Not localized: a camera was found, but farther from the position sent with the photo than that position’s accuracy allows. If the position was wrong, untick “Use my position” and send it again.',
};

/** The verdict of a rejected result `r`, given the page's words per stage. */
export function rejectionText(r, stageWords) {
  const reason = r.reason ? ` Reason: ${r.reason}.` : '';
  const server = SERVER_REJECTION_WORDS[r.code];
  if (server) return `${server}${reason}`;
  const stage = r.stage ? stageWords[r.stage] || r.stage : 'an unknown stage';
  return `Not localized. It was refused while ${stage}.${reason}`;
}
