#!/usr/bin/env bash
# End-to-end test of the web page in a real browser: Debian's chromium
# (/usr/bin/chromium, driven headless by playwright-core from the npm registry;
# no browser is downloaded) against the real `gail serve` on a free port, with
# a generated site. Artifacts: target/e2e/screenshot.png (desktop, after the
# result), target/e2e/lens.png and barrel.png (the 3D view of the photo drawn
# through a lens), target/e2e/position.png (an upload with the browser's position),
# target/e2e/phone.png (360 px wide), target/e2e/server.log.
#
#   web/e2e/run.sh            uses target/debug/gail (built if missing)
#   GAIL_BIN=path web/e2e/run.sh
#   GAIL_E2E_REQUIRE_PIPELINE=1   fail unless the server can localize
#   GAIL_E2E_REQUIRE_ACCEPTED=1   also fail unless the query photo is accepted
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT="$PWD/target/e2e"
mkdir -p "$OUT"
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$CHROMIUM" ]; then
  echo "e2e: $CHROMIUM is missing (apt-get install -y chromium)" >&2
  exit 1
fi

# Front-end packages (lock file), the check that the embedded bundle is
# current, and the page's unit tests (camera maths and wording; node's own runner).
if [ ! -d web/node_modules/playwright-core ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
  npm --prefix web ci --no-audit --no-fund
fi
node web/build.mjs --check
node --test web/test/

BIN="${GAIL_BIN:-target/debug/gail}"
if [ -z "${GAIL_BIN:-}" ]; then
  # Cargo builds the binary for the integration tests, with the same features
  # and profile as `cargo test`: after it (as in .ci/run) this is a no-op, where
  # `cargo build` would compile the crate again.
  cargo test --locked --no-run --test integration
fi

WORK="$(mktemp -d)"
SERVER=""
cleanup() {
  if [ -n "$SERVER" ]; then kill "$SERVER" 2>/dev/null || true; wait "$SERVER" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

# The default generated site (32 support photos, 640×480): smaller ones give
# the local SfM too few overlapping photos, and the query would be rejected.
"$BIN" synth --out "$WORK/site" --seed 5 --negatives 0
# Placed on the map (the frame's origin at 43.7° N, 10.4° E; its axes east, north, up),
# so that the page's "Use my position" hint has a location to narrow the search to.
node -e 'const fs = require("fs"); const f = process.argv[1]; const m = JSON.parse(fs.readFileSync(f, "utf8"));
m.geo = { latitude: 43.7, longitude: 10.4, height: 0 }; fs.writeFileSync(f, JSON.stringify(m, null, 2));' "$WORK/site/location.json"
"$BIN" serve --listen 127.0.0.1:0 --data-dir "$WORK/data" --location "$WORK/site" 2>"$OUT/server.log" &
SERVER=$!
BASE=""
# The server listens at once and loads the site in the background (SIFT of every
# support photo, pairs, index): a minute alone, several on a machine busy with builds.
for _ in $(seq 1 3000); do
  BASE="$(sed -n 's/.*listening on \(http:\/\/[0-9.:]*\).*/\1/p' "$OUT/server.log" | head -1)"
  [ -n "$BASE" ] && break
  if ! kill -0 "$SERVER" 2>/dev/null; then cat "$OUT/server.log" >&2; echo "e2e: the server did not start" >&2; exit 1; fi
  sleep 0.2
done
[ -n "$BASE" ] || { echo "e2e: no 'listening on' line from the server" >&2; exit 1; }
# It loads the site in the background: ready once /readyz says 200.
for _ in $(seq 1 3000); do
  curl -sf "$BASE/readyz" >/dev/null && break
  if ! kill -0 "$SERVER" 2>/dev/null; then cat "$OUT/server.log" >&2; echo "e2e: the server stopped" >&2; exit 1; fi
  sleep 0.2
done
curl -sf "$BASE/readyz" >/dev/null || { curl -s "$BASE/readyz" >&2; echo "e2e: the server did not get ready" >&2; exit 1; }

shopt -s nullglob
QUERIES=("$WORK"/site/queries/*.png "$WORK"/site/queries/*.jpg)
[ ${#QUERIES[@]} -gt 0 ] || { echo "e2e: the generated site has no query photo" >&2; exit 1; }
# Query 2 of seed 5 is one the pipeline accepts (gail eval on that site).
PHOTO="${QUERIES[2]:-${QUERIES[0]}}"
node web/e2e/e2e.mjs --base "$BASE" --photo "$PHOTO" --location-dir "$WORK/site" --out "$OUT" --chromium "$CHROMIUM"
