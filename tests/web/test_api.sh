#!/usr/bin/env bash
# tests/web/test_api.sh: the HTTP API of `isohyp serve` (tests/web/api_test.mjs): tokens,
# inputs by id only, malformed and oversized requests, 200 concurrent requests, stale
# previews cancelled, a clean stop, 200 slowloris and 2000 idle connections beside a
# normal request, links planted under --out, a killed server's private folders. Starts and stops its own server on a free loopback port.
source "$(dirname "$0")/../lib.sh"
source "$(dirname "$0")/web_lib.sh"
need_shared
need_tool node
# 2000 sockets at once (the idle-connection test): more descriptors than the usual 1024
[ "$(ulimit -n)" = unlimited ] || [ "$(ulimit -n)" -ge 4200 ] || ulimit -n 4200 2>/dev/null ||
  ulimit -n "$(ulimit -Hn)" 2>/dev/null || true
timeout 150 node "$WEB_DIR/api_test.mjs" "$ISOHYP" "$SHARED" "$TMP"
