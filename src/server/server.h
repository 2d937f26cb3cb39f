/* src/server/server.h: the HTTP server behind `isohyp serve` (src/cli/cmd_serve.c).
 *
 * One libmicrohttpd daemon, a thread per connection (so that a Server-Sent Events stream
 * may wait for its job without holding up other requests), bound to the address given
 * (loopback by default), with limits on connections and their idle time (below). On a
 * loopback address the Host header must be localhost, 127.0.0.1, [::1] or the --host
 * address, with an optional port (DNS rebinding). Routes (every /api/ route wants the access token, as
 * "Authorization: Bearer TOKEN" or "?token=TOKEN"; without it: 401):
 *
 *   GET  /?token=T              the web app (index.html; the token is required here too)
 *   GET  /app.js, /style.css, /leaflet/...   the app's other static files (public: they
 *                               hold no data), all built into the binary
 *   GET  /api/files             the inputs (catalog.h)
 *   GET  /api/files/{id}        one of them
 *   GET  /api/files/{id}/tiles  the test tiles of one input, GeoJSON in EPSG:4326
 *   POST /api/files/{id}/crs    {"epsg": N}: the CRS of an input that has none (or a wrong one)
 *   GET  /api/area              the area polygon, GeoJSON (null when none)
 *   PUT  /api/area              set it (a Feature or Polygon in EPSG:4326; null clears it);
 *                               saved to OUT/area.geojson
 *   GET  /api/options           the options table (include/isohyp/options.h), each with
 *                               its group (ih_param_group: the stage or layer it tunes)
 *   GET  /api/styles            the ISOM 2017-2 colours and patterns of the map's picture
 *                               (styles.h), for the preview's layers
 *   POST /api/command           {"options": {...}}: the equivalent `isohyp map` command line
 *   POST /api/preview           {"file": id, "tile": [i, j], "options": {...}, "compare":
 *                               {...} (a second set of options, optional), "layers":
 *                               true (the base map's layers too, preview_layers.h)}: an SSE
 *                               stream of progress and the preview (preview.h); a newer
 *                               preview cancels this one
 *   POST /api/generate          {"name": N, "files": [ids], "options": {...}, "area": GeoJSON
 *                               or null (absent: the saved area), "outputs": {"png",
 *                               "geojson", "dem": bool}, "overwrite": bool}: an SSE stream
 *                               of progress (with the time left) and the files written
 *                               under the output folder (generate.h); one map at a time
 *                               (409 while one is made)
 *   POST /api/generate/cancel   cancel the map being made: {"cancelled": bool}
 *   GET  /api/status            version, inputs, output folder, whether Generate can run
 *
 * Inputs are named by id, never by path; files are read only from the inputs and written
 * only under the output folder. Request bodies are JSON (src/server/json.c), at most
 * SERVE_MAX_BODY bytes (413 beyond), parsed strictly: unknown keys, wrong types and
 * values out of range are 400 with {"error": "..."}. A preview or a map whose estimated
 * cost (cost.h: contour levels, cells, bytes) is beyond what the server allows is 413 with
 * the estimate, before any work starts. Files under the output folder are written through
 * a handle on it, never through a link planted there (outdir.h).
 */
#ifndef IH_SERVER_SERVER_H
#define IH_SERVER_SERVER_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/options.h"
#include "isohyp/wmm.h"
#include "server/catalog.h"

#define SERVE_MAX_BODY ((size_t)1 << 20)
#define SERVE_TOKEN_HEX 32
/* Connections (http.c): at most this many at once (fewer when the descriptors allowed are
 * fewer), half of them from one address; one idle this long (no byte read or written:
 * headers or a body that stopped coming, a keep-alive connection left open) is closed; a
 * request body must arrive within SERVE_BODY_SECONDS. Event streams send a comment every
 * SSE keep-alive (jobs.c) well within the idle time. */
#define SERVE_MAX_CONNECTIONS 4096u
#define SERVE_IDLE_SECONDS 30
#define SERVE_BODY_SECONDS 60

typedef struct serve_config {
  const char *host;     /* numeric IPv4 or IPv6 address to bind */
  int port;             /* 0: any free port */
  const char *out_dir;  /* created if missing */
  int threads;          /* for the previews; <= 0: all cores */
  serve_catalog *catalog;
  const ih_wmm_model *wmm; /* for Generate's magnetic north; NULL: declination below */
  int have_declination;    /* declination given (--declination) */
  double declination;      /* degrees east */
  char magnetic_note[600]; /* why Generate cannot run ("" when it can) */
  char token[SERVE_TOKEN_HEX + 1];
  ih_param_files vector;   /* --vector FILE...: every map and command line has them */
} serve_config;

typedef struct serve_server serve_server;

/* Start listening. *port_out gets the port bound (useful with port 0). */
ih_status serve_start(const serve_config *cfg, serve_server **out, int *port_out, ih_error *err);
/* Stop: cancel the jobs, close the connections, free. */
void serve_stop(serve_server *s);

/* 32 hex characters from /dev/urandom into token (33 bytes). */
ih_status serve_make_token(char *token, ih_error *err);

#endif
