#!/usr/bin/env bash
# tests/web/test_layers.sh: the preview's base-map layers, their toggles and styles, the
# grouped parameters and the command line round trip (tests/web/layers_test.mjs), on the
# synthetic terrain of `isohyp demo` (no shared data needed). The page checks run in
# Debian's Chromium through playwright-core (tests/web/package-lock.json) when Chromium is
# installed; CI=true needs it.
source "$(dirname "$0")/../lib.sh"
source "$(dirname "$0")/web_lib.sh"
need_tool node
need_tool gdaltransform
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
if [ -x "$CHROMIUM" ]; then need_node_modules; else CHROMIUM=; fi
"$ISOHYP" demo -o "$TMP/demo" > "$TMP/demo.log" 2>&1 || { cat "$TMP/demo.log" >&2; echo "FAIL: isohyp demo" >&2; exit 1; }
timeout 300 node "$WEB_DIR/layers_test.mjs" "$ISOHYP" "$TMP/demo/demo.las" "$TMP/demo/demo.omap" "$TMP" "$CHROMIUM"
