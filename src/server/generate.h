/* src/server/generate.h: the Generate step of the web app (thesis §5.2): the whole area
 * (the chosen inputs, limited to the area polygon) to NAME.omap, and on request NAME.png,
 * NAME.geojson and NAME.tif, under the server's output folder, by the map pipeline
 * (include/isohyp/mapmaker.h, ih_mapmaker_run) with the parameters of the options table
 * (ih_params_apply), so that a generated map is the one `isohyp map` makes.
 *
 * Where files go: only OUT/NAME.EXT, NAME checked by generate_name_ok (letters, digits,
 * '-', '_', '.', not first, at most 64, not "area"). The run writes into a fresh folder
 * OUT/.NAME.partial-PID-RANDOM/ (mode 0700, made by mkdirat under a name no one holds) and
 * the files are moved into OUT/ only when every one of them was written (through a handle
 * on OUT, outdir.h: a link planted in OUT is replaced, never written through); on failure
 * or cancel the folder is removed: nothing half-written appears in OUT. A server killed
 * before that leaves its folder: the next server sweeps the folders of this pattern whose
 * server is gone (generate_sweep_partials), and nothing else.
 *
 * The area: GeoJSON in EPSG:4326 (the page's polygon) is first clipped to a box around
 * the data in longitude and latitude (the data's bounds reprojected, with a margin), so
 * that a polygon far larger than the data (the whole world) keeps only what PROJ can place
 * near it; each edge is then split into pieces of at most 1/256 of that box (at most 256
 * to an edge), so that an edge that crosses the data while its corners lie far away
 * stays where it was drawn; then reprojected to the inputs' CRS with PROJ (crs.h),
 * rounded to the 4 decimals of the file written beside the map as NAME.area.geojson, and handed to the DEM stage in memory (only the
 * DEM tiles touching it are mapped), so that the `isohyp map ... --polygon
 * OUT/NAME.area.geojson` line shown makes the same map.
 *
 * Events (SSE, as the preview's): "progress" {stage, done, total (per mille),
 * elapsed_s, eta_s (null until 2 % is done: elapsed · (1000 − done) / done)}, then
 * "result" {files: [{name, bytes}], summary...} or "error" {message}, or "cancelled".
 * A cancelled job (POST /api/generate/cancel, the client going away, the server stopping)
 * stops at the pipeline's next progress call.
 */
#ifndef IH_SERVER_GENERATE_H
#define IH_SERVER_GENERATE_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

#include "isohyp/dem.h"
#include "isohyp/error.h"
#include "isohyp/options.h"
#include "isohyp/wmm.h"
#include "server/jobs.h"

#define GENERATE_NAME_MAX 64
#define GENERATE_PARTIAL ".partial-" /* in the private folder's name, .NAME.partial-PID-HEX8 */

/* Who is generating: at most one map at a time. */
typedef struct generate_slot {
  pthread_mutex_t mu;
  uint64_t busy; /* the ticket of the running map, 0 when none */
  uint64_t next;
} generate_slot;

/* The files a map run writes, OUT/NAME.EXT: one table for writing them, moving them into
 * place, checking that none exists and listing them in the result. */
typedef enum generate_file {
  GENERATE_OMAP,
  GENERATE_PNG,
  GENERATE_GEOJSON,
  GENERATE_DEM,
  GENERATE_AREA,
  GENERATE_HILLSHADE, /* the map's templates (src/pipeline/map_templates.c), in its order */
  GENERATE_SLOPE,
  GENERATE_CANOPY,
  GENERATE_VEGDENSITY,
  GENERATE_FILES
} generate_file;
extern const char *const generate_file_ext[GENERATE_FILES]; /* "omap", ..., "area.geojson" */

/* The area in the inputs' CRS: rings (the first the outline) of x, y vertices, as written
 * to NAME.area.geojson (4 decimals), and their bounding box xmin, ymin, xmax, ymax. */
typedef struct generate_area {
  double *xy;
  size_t *ring_n, rings;
  double bbox[4];
} generate_area;

typedef struct generate_request {
  char **inputs;          /* paths (owned) */
  size_t n;
  char *crs;              /* the inputs' CRS when a user set it (WKT, owned), else NULL */
  generate_area *area;    /* in the inputs' CRS (owned), NULL: the whole inputs */
  ih_params opt;
  char *out_dir, *name;   /* owned */
  int out_fd;             /* a handle on out_dir (the server's, not owned) */
  int png, geojson, dem, overwrite;
  int threads;
  const ih_wmm_model *wmm; /* the server's (NULL: declination as given) */
  double declination;
  char *command;          /* the `isohyp map` line (owned, may be NULL) */
  generate_slot *slot;
  uint64_t ticket;        /* its hold on the slot, released when the job is freed */
  int ran;                /* the map run has finished: templates says how many it wrote */
  size_t templates;
} generate_request;

void generate_request_free(void *req);
/* A job_fn: arg is a generate_request. */
void generate_run(serve_job *job, void *arg);

/* Remove the private folders of Generate runs whose server is gone (killed before it
 * could clean up): directories in out_fd named .NAME.partial-PID-HEX8 whose PID runs no
 * process, and .NAME.partial-N of the servers before PIDs were in the name. Nothing else
 * is touched (a link is never followed). Returns how many were removed. */
int generate_sweep_partials(int out_fd);

/* 0 when name (after dropping a trailing ".omap") is a safe output name; copies it to
 * out (GENERATE_NAME_MAX + 1 bytes). -1 with a message otherwise. */
int generate_name_ok(const char *name, char *out, char *msg, size_t size);

/* Does the request write file k? The templates: before the run every one the options ask
 * for (opt.templates), after it the ones the run wrote. */
int generate_wants(const generate_request *r, generate_file k);

/* The area (a GeoJSON Feature with a Polygon in EPSG:4326, as area.h keeps it) in the
 * CRS wkt, clipped near data_ext (xmin, ymin, xmax, ymax in that CRS; NULL: the world) and
 * densified as said above: *out (generate_area_free; no rings when the outline falls
 * outside the data). */
ih_status generate_area_to_crs(const char *feature4326, const char *wkt, const double *data_ext,
                               generate_area **out, ih_error *err);
void generate_area_free(generate_area *a);
/* The area as a GeoJSON FeatureCollection (malloc'd; NULL when out of memory). */
char *generate_area_geojson(const generate_area *a);
/* The area for the DEM stage (dem.h), in memory; a borrows from it. */
ih_dem_area_shape generate_area_shape(const generate_area *a);

/* The slot: a ticket (non-zero) when it was free, 0 when a map is being made; release
 * frees it only for the ticket that holds it. */
uint64_t generate_slot_take(generate_slot *s);
void generate_slot_release(generate_slot *s, uint64_t ticket);

#endif
