#!/usr/bin/env bash
# tests/web/test_api.sh: the HTTP API of `isohyp serve` (tests/web/api_test.mjs): tokens,
# inputs by id only, malformed and oversized requests, 200 concurrent requests, stale
# previews cancelled, a clean stop. Starts and stops its own server on a free loopback port.
source "$(dirname "$0")/../lib.sh"
source "$(dirname "$0")/web_lib.sh"
need_shared
need_tool node
timeout 150 node "$WEB_DIR/api_test.mjs" "$ISOHYP" "$SHARED" "$TMP"
