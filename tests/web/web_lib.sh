# tests/web/web_lib.sh: sourced by the web tests after tests/lib.sh: node, and
# playwright-core from tests/web/package-lock.json (npm ci when node_modules is missing).
WEB_DIR=$(cd "$(dirname "$0")" && pwd)
need_node_modules() {
  need_tool node
  need_tool npm
  if [ ! -f "$WEB_DIR/node_modules/playwright-core/package.json" ]; then
    npm ci --prefix "$WEB_DIR" --no-audit --no-fund >/dev/null 2>&1 ||
      { echo "FAIL: npm ci --prefix $WEB_DIR failed" >&2; exit 1; }
  fi
}
