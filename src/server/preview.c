/* src/server/preview.c: a preview of a test tile and its neighbours (preview.h): the
 * method, contours, a hillshade PNG in Web Mercator and GeoJSON in EPSG:4326. */
#include "server/preview.h"

#include <cpl_vsi.h>
#include <gdal.h>
#include <gdal_utils.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/ih_base.h"
#include "isohyp/contour.h"
#include "isohyp/crs.h"
#include "isohyp/dem.h"
#include "isohyp/hillshade.h"
#include "isohyp/method.h"
#include "isohyp/parallel.h"
#include "isohyp/score.h"
#include "isohyp/smooth.h"
#include "server/json.h"
#include "server/preview_layers.h"

#define INDEX_EVERY 5  /* every 5th contour is an index contour (ISOM 2017-2 102) */
#define MAX_TILE_CELLS ((size_t)4096 * 4096)

void preview_cache_init(preview_cache *c) {
  memset(c, 0, sizeof *c);
  pthread_mutex_init(&c->mu, NULL);
}

void preview_cache_free(preview_cache *c) {
  free(c->win_key);
  ih_raster_free(&c->win);
  free(c->png_key);
  free(c->png);
  free(c->layers_key);
  preview_layers_free(&c->layers);
  pthread_mutex_destroy(&c->mu);
}

/* The key of what an input gives: path, size, mtime, CRS, resolution, and `what`. */
static char *cache_key(const serve_snapshot *in, double res, const char *what) {
  struct stat sb;
  if (stat(in->path, &sb)) return NULL;
  uint64_t h = 1469598103934665603ull; /* FNV-1a of the CRS */
  for (const char *p = in->crs_wkt ? in->crs_wkt : ""; *p; p++)
    h = (h ^ (unsigned char)*p) * 1099511628211ull;
  size_t n = strlen(in->path) + strlen(what) + 128;
  char *k = malloc(n);
  if (k)
    snprintf(k, n, "%s|%lld|%lld.%09ld|%016llx|%.17g|%s", in->path, (long long)sb.st_size,
             (long long)sb.st_mtim.tv_sec, (long)sb.st_mtim.tv_nsec, (unsigned long long)h, res,
             what);
  return k;
}

static int raster_copy(const ih_raster *a, ih_raster *b) {
  ih_error e;
  if (ih_raster_alloc(b, a->nx, a->ny, a->x0, a->y0, a->dx, a->dy, a->crs_wkt, &e)) return -1;
  memcpy(b->z, a->z, a->nx * a->ny * sizeof *a->z);
  b->has_nodata = a->has_nodata;
  b->nodata = a->nodata;
  return 0;
}

void preview_request_free(void *p) {
  preview_request *r = p;
  if (!r) return;
  catalog_snapshot_free(&r->input);
  free(r->command);
  free(r);
}

/* One variant of a tile: the contours of one set of options, and their score. */
typedef struct tile_variant {
  ih_contour_set set;
  ih_score score;
  ih_honesty honesty;   /* |T − level| at the vertices of the set scored (score.h) */
  int scored;           /* 0 when the tile has no valid cell */
  double method_ms;
  ih_method_stats mstats;
} tile_variant;

/* One tile of the preview: its core samples [c0, c1] x [r0, r1] (inclusive: neighbours
 * share their border samples, so their contours meet exactly) and what came out. */
#define IH_PREVIEW_OPTIMIZE_S 2.0

typedef struct tile_out {
  int i, j;
  int c0, c1, r0, r1;
  tile_variant v[2];    /* the options, and the compared ones */
  ih_contour_set base;
  ih_status st;
  ih_error err;
} tile_out;

typedef struct run_ctx {
  serve_job *job;
  const preview_request *req;
  const ih_raster *win;  /* the DEM read: the tiles' union and a margin */
  int wc0, wr0;          /* the window's first column and row in the input's grid */
  int radius;            /* smoothing overlap, cells */
  double res_m;          /* cell size in metres, for the hillshade */
  double eps;            /* RDP tolerance in map units */
  ih_method_units units; /* of the window, for ih_method_run */
  ih_method_options method_opts[2];  /* each variant's method options (metres) */
  ih_method_options method_units[2]; /* and in the window's units (the contour levels and
                                      * the score's are those) */
  tile_out *tiles;
  size_t ntiles;
  double optimize_limit;    /* seconds per window for method optimize (see preview_run) */
  /* naive and optimize: A over the whole window, by ih_method_run as a seamless mosaic
   * (as a map makes it), per variant; and the stats of its windows */
  float *mosaic_A[2];
  ih_mosaic_tile *mosaic_w[2];
  size_t mosaic_n[2];
  /* with the layers: where the map draws no contours (water; preview_layers.h blank), and
   * the column and row of the window's first cell in it */
  const ih_raster *blank;
  long blank_c0, blank_r0;
  uint64_t done, total;
  pthread_mutex_t mu;
} run_ctx;

static int tick(run_ctx *c) {
  pthread_mutex_lock(&c->mu);
  uint64_t d = ++c->done;
  pthread_mutex_unlock(&c->mu);
  return job_progress(c->job, d, c->total);
}

/* Copy the window rows/cols [x0, x0+nx) x [y0, y0+ny) of `win` (its own indices). */
static void copy_block(const ih_raster *win, int x0, int y0, int nx, int ny, float *dst) {
  for (int r = 0; r < ny; r++)
    memcpy(dst + (size_t)r * nx, win->z + (size_t)(y0 + r) * win->nx + x0, (size_t)nx * sizeof *dst);
}

/* The method of o on the block (bnx x bny cells whose first is window cell bx0, by0) into
 * A. raw and smooth: ih_method_run on the block as one tile (the block holds the
 * smoothing radius around the core, so the core has the whole DEM's values, smooth.h);
 * naive and optimize: the block of the window's seamless A, and the stats of the window
 * whose core holds the block's centre. */
static ih_status run_method(run_ctx *c, const ih_params *o, float *block, int bnx, int bny,
                            int bx0, int by0, float *A, ih_method_stats *ms, ih_error *err) {
  memset(ms, 0, sizeof *ms);
  const int v = o == &c->req->opt ? 0 : 1;
  if (o->method == IH_METHOD_RAW || o->method == IH_METHOD_SMOOTH) {
    ih_raster B = {.z = block, .nx = (size_t)bnx, .ny = (size_t)bny, .dx = c->win->dx,
                   .dy = c->win->dy, .x0 = c->win->x0 + bx0 * c->win->dx,
                   .y0 = c->win->y0 - by0 * c->win->dy, .has_nodata = c->win->has_nodata,
                   .nodata = c->win->nodata};
    return ih_method_run(&B, c->units, &c->method_opts[v], NULL, A, ms, err);
  }
  if (!c->mosaic_A[v]) return ih_fail(err, IH_ERR_ARG, "preview: no result of method %s",
                                      ih_method_name(o->method));
  for (int r = 0; r < bny; r++)
    memcpy(A + (size_t)r * bnx, c->mosaic_A[v] + (size_t)(by0 + r) * c->win->nx + bx0,
           (size_t)bnx * sizeof *A);
  size_t mx = (size_t)(bx0 + bnx / 2), my = (size_t)(by0 + bny / 2);
  for (size_t k = 0; k < c->mosaic_n[v]; k++) {
    const ih_mosaic_tile *w = &c->mosaic_w[v][k];
    if (mx >= w->core_col0 && mx < w->core_col0 + w->core_nx && my >= w->core_row0 &&
        my < w->core_row0 + w->core_ny)
      *ms = w->stats;
  }
  return IH_OK;
}

typedef struct {
  run_ctx *c;
  int v;
} mosaic_user;

static int mosaic_progress(void *user, uint64_t done, uint64_t total) {
  (void)done, (void)total;
  return job_stale(((run_ctx *)user)->job);
}

static int mosaic_window(void *user, const ih_mosaic_tile *t) {
  mosaic_user *u = user;
  ih_mosaic_tile *a = realloc(u->c->mosaic_w[u->v], (u->c->mosaic_n[u->v] + 1) * sizeof *a);
  if (!a) return 1;
  a[u->c->mosaic_n[u->v]] = *t;
  a[u->c->mosaic_n[u->v]].A = NULL;
  u->c->mosaic_w[u->v] = a;
  u->c->mosaic_n[u->v]++;
  return job_stale(u->c->job);
}

/* The method options of variant v (the one mapping of the table, then the one unit
 * conversion), and for naive / optimize its run over the whole window (ih_method_run in
 * 3 x 3 seamless windows: the test area's tiles and the margin) into c->mosaic_A[v]. */
static ih_status run_mosaic(run_ctx *c, int v, int threads, ih_error *err) {
  const ih_params *o = v ? &c->req->cmp : &c->req->opt;
  ih_method_options *mo_v = &c->method_opts[v];
  ih_method_options_default(mo_v);
  ih_params_method_options(o, mo_v);
  mo_v->smooth.threads = 1; /* the tiles run in parallel */
  ih_status st = ih_method_options_in_units(mo_v, c->units, &c->method_units[v], err);
  if (st || (o->method != IH_METHOD_NAIVE && o->method != IH_METHOD_OPTIMIZE)) return st;
  size_t n = c->win->nx * c->win->ny;
  c->mosaic_A[v] = malloc(n * sizeof *c->mosaic_A[v]);
  if (!c->mosaic_A[v]) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  ih_method_options mo = *mo_v;
  ih_mosaic_options mzo;
  ih_mosaic_options_default(&mzo);
  size_t side = c->win->nx > c->win->ny ? c->win->nx : c->win->ny;
  int tile = (int)((side - (size_t)mzo.overlap + 2) / 3) + mzo.overlap;
  if (tile < 3 * mzo.overlap) { /* a small window: one tile, or smaller overlaps */
    tile = tile < 16 ? 16 : tile;
    mzo.overlap = tile / 3 & ~1;
    if (mzo.overlap < 2) mzo.overlap = 2;
    mzo.blend = mzo.overlap / 2 - 1;
  }
  mzo.tile = tile;
  mzo.threads = threads;
  /* the windows run in rings 1, 4, 4: 1 + 2 * ceil(4 / threads) slots one after another */
  mo.optimize.time_limit = c->optimize_limit / (1 + 2 * ((4 + threads - 1) / threads));
  mosaic_user u = {c, v};
  mzo.progress = (ih_progress){mosaic_progress, c};
  mzo.on_tile = mosaic_window;
  mzo.on_tile_user = &u;
  return ih_method_run(c->win, c->units, &mo, &mzo, c->mosaic_A[v], NULL, err);
}

/* No contours where the map draws none (water): the cells of the method's surface that the
 * map run blanked (c->blank, on the same grid of the input) set to NaN, as map_run.c does
 * to its own surface before contouring. core: the tile's core, whose first cell is window
 * cell (cx0, cy0). */
static void blank_core(const run_ctx *c, ih_raster *core, int cx0, int cy0) {
  const ih_raster *b = c->blank;
  if (!b || !b->z) return;
  for (size_t r = 0; r < core->ny; r++) {
    long br = c->blank_r0 + cy0 + (long)r;
    if (br < 0 || br >= (long)b->ny) continue;
    for (size_t k = 0; k < core->nx; k++) {
      long bc = c->blank_c0 + cx0 + (long)k;
      if (bc >= 0 && bc < (long)b->nx && isnan(b->z[(size_t)br * b->nx + (size_t)bc]))
        core->z[r * core->nx + k] = NAN;
    }
  }
}

static int tile_work(void *vctx, size_t item, int worker) {
  (void)worker;
  run_ctx *c = vctx;
  tile_out *t = &c->tiles[item];
  if (job_stale(c->job)) return 1;
  /* the core in window indices, and the block read for it (core + radius, clipped) */
  int cx0 = t->c0 - c->wc0, cx1 = t->c1 - c->wc0, cy0 = t->r0 - c->wr0, cy1 = t->r1 - c->wr0;
  int bx0 = cx0 - c->radius, bx1 = cx1 + c->radius, by0 = cy0 - c->radius, by1 = cy1 + c->radius;
  if (bx0 < 0) bx0 = 0;
  if (by0 < 0) by0 = 0;
  if (bx1 > (int)c->win->nx - 1) bx1 = (int)c->win->nx - 1;
  if (by1 > (int)c->win->ny - 1) by1 = (int)c->win->ny - 1;
  int bnx = bx1 - bx0 + 1, bny = by1 - by0 + 1;
  int cnx = cx1 - cx0 + 1, cny = cy1 - cy0 + 1;
  float *block = malloc((size_t)bnx * bny * sizeof *block);
  float *A = malloc((size_t)bnx * bny * sizeof *A);
  ih_raster core = {0}, truth = {0};
  if (!block || !A) {
    free(block);
    free(A);
    t->st = ih_fail(&t->err, IH_ERR_NOMEM, "out of memory");
    return 1;
  }
  copy_block(c->win, bx0, by0, bnx, bny, block);
  double x0 = c->win->x0 + cx0 * c->win->dx, y0 = c->win->y0 - cy0 * c->win->dy;
  t->st = ih_raster_alloc(&core, (size_t)cnx, (size_t)cny, x0, y0, c->win->dx, c->win->dy, NULL,
                          &t->err);
  if (t->st == IH_OK)
    t->st = ih_raster_alloc(&truth, (size_t)cnx, (size_t)cny, x0, y0, c->win->dx, c->win->dy,
                            NULL, &t->err);
  size_t valid = 0;
  if (t->st == IH_OK)
    for (int r = 0; r < cny; r++) {
      const float *src = block + (size_t)(cy0 - by0 + r) * bnx + (cx0 - bx0);
      memcpy(truth.z + (size_t)r * cnx, src, (size_t)cnx * sizeof *truth.z);
      for (int k = 0; k < cnx; k++) valid += !isnan(src[k]);
    }
  for (int v = 0; v < 1 + c->req->compare && t->st == IH_OK; v++) {
    const ih_params *o = v ? &c->req->cmp : &c->req->opt;
    tile_variant *tv = &t->v[v];
    double m0 = 1e3 * ih_now_seconds();
    t->st = run_method(c, o, block, bnx, bny, bx0, by0, A, &tv->mstats, &t->err);
    tv->method_ms = 1e3 * ih_now_seconds() - m0;
    if (t->st) break;
    for (int r = 0; r < cny; r++)
      memcpy(core.z + (size_t)r * cnx, A + (size_t)(cy0 - by0 + r) * bnx + (cx0 - bx0),
             (size_t)cnx * sizeof *core.z);
    blank_core(c, &core, cx0, cy0);
    ih_contour_options co;
    ih_contour_options_default(&co);
    co.interval = c->method_units[v].score.interval;
    t->st = ih_contours_extract(&core, &co, &tv->set, &t->err);
    if (t->st == IH_OK) t->st = ih_contours_simplify(&tv->set, c->eps, NULL, &t->err);
    /* the score of the contours drawn: S_λ(core | the tile's DEM) */
    if (t->st == IH_OK && valid > 0 && cnx >= 2 && cny >= 2) {
      ih_score_options so;
      ih_score_options_default(&so);
      so.interval = c->method_units[v].score.interval;
      so.lambda = c->method_units[v].score.lambda;
      so.min_slope = c->method_units[v].score.min_slope;
      so.knoll_area = c->method_units[v].score.knoll_area;
      so.simplify = c->eps;
      t->st = ih_score_contours(&truth, &tv->set, &so, &tv->score, NULL, &t->err);
      if (t->st == IH_OK)
        t->st = ih_score_honesty(&truth, &tv->set, so.interval, &tv->honesty, &t->err);
      if (t->st == IH_OK) tv->scored = 1;
      else ih_error_prefix(&t->err, "score: ");
    }
  }
  if (t->st == IH_OK && c->req->opt.basemap > 0 && job_stale(c->job)) t->st = IH_ERR_CANCELLED;
  if (t->st == IH_OK && c->req->opt.basemap > 0) { /* the base map: raw contours, dense */
    ih_contour_options co;
    ih_contour_options_default(&co);
    co.interval = c->req->opt.basemap / c->units.z_metres;
    t->st = ih_contours_extract(&truth, &co, &t->base, &t->err);
    if (t->st == IH_OK) t->st = ih_contours_simplify(&t->base, c->eps, NULL, &t->err);
  }
  ih_raster_free(&core);
  ih_raster_free(&truth);
  free(block);
  free(A);
  if (t->st) {
    ih_error_prefix(&t->err, "tile %d,%d: ", t->i, t->j);
    return 1;
  }
  return tick(c) ? 1 : 0;
}

/* ---- output ---- */

static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static char *data_url_png(const unsigned char *d, size_t n) {
  static const char head[] = "data:image/png;base64,";
  size_t len = sizeof head - 1 + 4 * ((n + 2) / 3);
  char *out = malloc(len + 1), *o;
  if (!out) return NULL;
  memcpy(out, head, sizeof head - 1);
  o = out + sizeof head - 1;
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    unsigned v = (unsigned)d[i] << 16 | (unsigned)d[i + 1] << 8 | d[i + 2];
    *o++ = b64[v >> 18], *o++ = b64[(v >> 12) & 63], *o++ = b64[(v >> 6) & 63], *o++ = b64[v & 63];
  }
  if (i < n) {
    unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0);
    *o++ = b64[v >> 18], *o++ = b64[(v >> 12) & 63];
    *o++ = i + 1 < n ? b64[(v >> 6) & 63] : '=';
    *o++ = '=';
  }
  *o = '\0';
  return out;
}

/* The hillshade (nx x ny bytes, 0 = none, georeferenced by gt/wkt) warped to EPSG:3857 as
 * a grey + alpha PNG data URL; bounds = south, west, north, east in degrees. */
static ih_status hillshade_png(const uint8_t *shade, int nx, int ny, const double gt[6],
                               const char *wkt, uint64_t job_id, char **url, double bounds[4],
                               ih_error *err) {
  *url = NULL;
  GDALDriverH mem = GDALGetDriverByName("MEM"), png = GDALGetDriverByName("PNG");
  if (!mem || !png) return ih_fail(err, IH_ERR_UNSUPPORTED, "GDAL lacks its MEM or PNG driver");
  GDALDatasetH src = GDALCreate(mem, "", nx, ny, 1, GDT_Byte, NULL);
  if (!src) return ih_fail(err, IH_ERR_NOMEM, "hillshade: %s", CPLGetLastErrorMsg());
  ih_status st = IH_OK;
  GDALSetGeoTransform(src, (double *)gt);
  GDALSetProjection(src, wkt);
  GDALRasterBandH b = GDALGetRasterBand(src, 1);
  GDALSetRasterNoDataValue(b, 0);
  if (GDALRasterIO(b, GF_Write, 0, 0, nx, ny, (void *)shade, nx, ny, GDT_Byte, 0, 0) != CE_None)
    st = ih_fail(err, IH_ERR_IO, "hillshade: %s", CPLGetLastErrorMsg());
  GDALDatasetH warped = NULL;
  if (st == IH_OK) {
    char *argv[] = {"-of", "MEM", "-t_srs", "EPSG:3857", "-r", "bilinear", "-dstalpha",
                    "-srcnodata", "0", "-q", NULL};
    GDALWarpAppOptions *wo = GDALWarpAppOptionsNew(argv, NULL);
    int usage = 0;
    warped = wo ? GDALWarp("", NULL, 1, &src, wo, &usage) : NULL;
    if (wo) GDALWarpAppOptionsFree(wo);
    if (!warped) st = ih_fail(err, IH_ERR_CRS, "hillshade: warping to EPSG:3857 failed: %s",
                              CPLGetLastErrorMsg());
  }
  if (st == IH_OK) {
    char name[96];
    snprintf(name, sizeof name, "/vsimem/isohyp_preview_%llu.png", (unsigned long long)job_id);
    GDALDatasetH p = GDALCreateCopy(png, name, warped, FALSE, NULL, NULL, NULL);
    if (!p) {
      st = ih_fail(err, IH_ERR_IO, "hillshade: writing the PNG failed: %s", CPLGetLastErrorMsg());
    } else {
      GDALClose(p);
      vsi_l_offset len = 0;
      GByte *bytes = VSIGetMemFileBuffer(name, &len, TRUE);
      if (bytes) {
        *url = data_url_png(bytes, (size_t)len);
        VSIFree(bytes);
      }
      VSIUnlink(name);
      if (!*url) st = ih_fail(err, IH_ERR_NOMEM, "hillshade: out of memory");
    }
    double wg[6];
    GDALGetGeoTransform(warped, wg);
    double mx[2] = {wg[0], wg[0] + GDALGetRasterXSize(warped) * wg[1]};
    double my[2] = {wg[3] + GDALGetRasterYSize(warped) * wg[5], wg[3]};
    ih_crs *merc = NULL;
    if (st == IH_OK && (st = ih_crs_from_user_string("EPSG:3857", &merc, err)) == IH_OK) {
      st = ih_crs_transform_to(merc, "EPSG:4326", mx, my, 2, err);
      bounds[0] = my[0], bounds[1] = mx[0], bounds[2] = my[1], bounds[3] = mx[1];
    }
    ih_crs_free(merc);
  }
  if (warped) GDALClose(warped);
  GDALClose(src);
  if (st) {
    free(*url);
    *url = NULL;
  }
  return st;
}

/* One contour set as GeoJSON features in EPSG:4326; counts features and vertices. */
static ih_status features_json(json_w *w, const ih_contour_set *set, ih_crs_transformer *tr,
                               int ti, int tj, double interval, size_t *nfeat, size_t *nvert,
                               size_t *nindex, ih_error *err) {
  double *x = NULL, *y = NULL;
  size_t cap = 0;
  for (size_t k = 0; k < set->count; k++) {
    const ih_polyline *l = &set->lines[k];
    if (l->n > cap) {
      cap = l->n * 2;
      double *nx = realloc(x, cap * sizeof *x), *ny = nx ? realloc(y, cap * sizeof *y) : NULL;
      if (nx) x = nx;
      if (ny) y = ny;
      if (!nx || !ny) {
        free(x), free(y);
        return ih_fail(err, IH_ERR_NOMEM, "out of memory");
      }
    }
    for (size_t v = 0; v < l->n; v++) x[v] = l->xy[2 * v], y[v] = l->xy[2 * v + 1];
    ih_status st = ih_crs_transformer_apply(tr, x, y, l->n, err);
    if (st) {
      free(x), free(y);
      return st;
    }
    long long step = llround(l->level / interval);
    int index = step % INDEX_EVERY == 0;
    json_w_object(w);
    json_w_kv_str(w, "type", "Feature");
    json_w_key(w, "properties");
    json_w_object(w);
    json_w_kv_num(w, "level", l->level);
    json_w_kv_bool(w, "index", index);
    json_w_kv_bool(w, "closed", l->closed);
    json_w_key(w, "tile");
    json_w_array(w);
    json_w_int(w, ti);
    json_w_int(w, tj);
    json_w_array_end(w);
    json_w_object_end(w);
    json_w_key(w, "geometry");
    json_w_object(w);
    json_w_kv_str(w, "type", "LineString");
    json_w_key(w, "coordinates");
    json_w_array(w);
    for (size_t v = 0; v < l->n; v++) {
      json_w_array(w);
      json_w_fixed(w, x[v], 7);
      json_w_fixed(w, y[v], 7);
      json_w_array_end(w);
    }
    json_w_array_end(w);
    json_w_object_end(w);
    json_w_object_end(w);
    (*nfeat)++;
    *nvert += l->n;
    *nindex += index;
  }
  free(x), free(y);
  return IH_OK;
}

/* A FeatureCollection of every tile's lines: variant `which` (0 the options, 1 the
 * compared ones) or, for which = -1, the base map. */
static ih_status collection_json(json_w *w, const tile_out *tiles, size_t nt, int which,
                                 ih_crs_transformer *tr, double interval, size_t *nfeat,
                                 size_t *nvert, size_t *nindex, ih_error *err) {
  ih_status st = IH_OK;
  json_w_object(w);
  json_w_kv_str(w, "type", "FeatureCollection");
  json_w_key(w, "features");
  json_w_array(w);
  for (size_t k = 0; k < nt && st == IH_OK; k++)
    st = features_json(w, which < 0 ? &tiles[k].base : &tiles[k].v[which].set, tr, tiles[k].i,
                       tiles[k].j, interval, nfeat, nvert, nindex, err);
  json_w_array_end(w);
  json_w_object_end(w);
  return st;
}

static void options_applied(json_w *w, const ih_params *o, int dem_input, int layers) {
  json_w_key(w, "applied");
  json_w_array(w);
  /* the layers' options (each option's group names its layer, options.h) */
  for (size_t k = 0; layers && k < ih_param_count(); k++) {
    const char *g = ih_param_group(ih_param_at(k));
    if (strcmp(g, "contours") && strcmp(g, "map")) json_w_string(w, ih_param_at(k)->name);
  }
  json_w_string(w, "interval");
  json_w_string(w, "method");
  if (o->method != IH_METHOD_RAW) json_w_string(w, "iterations");
  if (o->method != IH_METHOD_RAW) json_w_string(w, "max-shift");
  if (o->method == IH_METHOD_NAIVE) json_w_string(w, "naive-steps");
  if (o->method == IH_METHOD_OPTIMIZE) {
    json_w_string(w, "optimize-evaluations");
    json_w_string(w, "optimize-seed");
  }
  json_w_string(w, "basemap");
  json_w_string(w, "lambda");
  if (!dem_input) json_w_string(w, "res");
  json_w_array_end(w);
  json_w_key(w, "pending");
  json_w_array(w);
  /* the map's cartography, drawn by Generate, not by the preview */
  static const char *const later[] = {"knoll-min", "knoll-max", "bezier-error", "form-lines",
                                      "scale"};
  for (size_t k = 0; k < sizeof later / sizeof *later; k++) json_w_string(w, later[k]);
  for (size_t k = 0; !layers && k < ih_param_count(); k++) {
    const char *g = ih_param_group(ih_param_at(k));
    if (strcmp(g, "contours") && strcmp(g, "map")) json_w_string(w, ih_param_at(k)->name);
  }
  if (dem_input) json_w_string(w, "res");
  json_w_array_end(w);
}

/* The lines that weigh most in the score of variant v (issue 16 item 3): the IH_TOP_LINES
 * lines of the scored tiles with the largest F, each with its tile, its index among the
 * features of the variant's FeatureCollection (tile by tile, line by line, as
 * collection_json writes them), level, length (metres), vertices, closed, F and share of
 * λ·energy. The page's S is the mean over the scored tiles of mse + λ·energy, so a line's
 * share is its F over the sum of the scored tiles' energies. */
#define IH_TOP_LINES 3
static void top_lines_json(json_w *w, const tile_out *tiles, size_t nt, int v, double xy_metres,
                           const ih_score_options *sc) {
  struct {
    double F;
    size_t tile, line, feature;
  } top[IH_TOP_LINES];
  size_t ntop = 0, feature0 = 0;
  double total = 0;
  for (size_t k = 0; k < nt; k++) {
    const tile_variant *tv = &tiles[k].v[v];
    for (size_t i = 0; tv->scored && i < tv->set.count; i++) {
      double F = ih_score_line_energy(&tv->set.lines[i], sc); /* 0: a dot (score.h) */
      total += F;
      size_t at = ntop < IH_TOP_LINES ? ntop++ : IH_TOP_LINES;
      if (at == IH_TOP_LINES) {
        if (!(F > top[IH_TOP_LINES - 1].F)) continue;
        at = IH_TOP_LINES - 1;
      }
      for (; at > 0 && top[at - 1].F < F; at--) top[at] = top[at - 1];
      top[at].F = F, top[at].tile = k, top[at].line = i, top[at].feature = feature0 + i;
    }
    feature0 += tv->set.count;
  }
  json_w_key(w, "top_lines");
  json_w_array(w);
  for (size_t t = 0; t < ntop; t++) {
    const ih_polyline *l = &tiles[top[t].tile].v[v].set.lines[top[t].line];
    json_w_object(w);
    json_w_key(w, "tile");
    json_w_int_pair(w, tiles[top[t].tile].i, tiles[top[t].tile].j);
    json_w_kv_int(w, "feature", (long long)top[t].feature);
    json_w_kv_num(w, "level", l->level);
    json_w_kv_num(w, "length", ih_polyline_length(l) * xy_metres);
    json_w_kv_int(w, "vertices", (long long)l->n);
    json_w_kv_bool(w, "closed", l->closed);
    json_w_kv_num(w, "F", top[t].F);
    json_w_kv_num(w, "share", total > 0 ? top[t].F / total : 0);
    json_w_object_end(w);
  }
  json_w_array_end(w);
}

/* The score of variant v: the mean over the tiles with data of S_λ, mse, energy and
 * λ·energy (the two terms of S side by side), the honesty over all their vertices, each
 * tile's, and the lines that weigh most. */
static void score_json(json_w *w, const tile_out *tiles, size_t nt, int v, const ih_params *o,
                       double xy_metres, const ih_score_options *sc) {
  double S = 0, mse = 0, en = 0, ms = 0, hmax = 0;
  size_t n = 0, evals = 0, hv = 0, hq = 0, hh = 0;
  for (size_t k = 0; k < nt; k++) {
    const tile_variant *tv = &tiles[k].v[v];
    ms += tv->method_ms;
    evals += (size_t)tv->mstats.evaluations;
    if (!tv->scored) continue;
    S += tv->score.S, mse += tv->score.mse, en += tv->score.energy;
    hv += tv->honesty.vertices, hq += tv->honesty.over_quarter, hh += tv->honesty.over_half;
    if (tv->honesty.max > hmax) hmax = tv->honesty.max;
    n++;
  }
  if (!n) {
    json_w_null(w);
    return;
  }
  json_w_object(w);
  json_w_kv_num(w, "S", S / n);
  json_w_kv_num(w, "mse", mse / n);
  json_w_kv_num(w, "energy", en / n);
  json_w_kv_num(w, "lambda_energy", o->lambda * en / n);
  json_w_kv_num(w, "lambda", o->lambda);
  json_w_kv_int(w, "tiles", (long long)n);
  json_w_kv_fixed(w, "method_ms", ms, 1);
  json_w_kv_int(w, "evaluations", (long long)evals);
  /* honesty over all the tiles' vertices (score.h): the shares off the ground by more than
   * interval/4 and interval/2 (0 without vertices), the largest |T − level| in the DEM's z */
  json_w_kv_num(w, "off_quarter", hv ? (double)hq / (double)hv : 0);
  json_w_kv_num(w, "off_half", hv ? (double)hh / (double)hv : 0);
  json_w_kv_num(w, "off_max", hmax);
  json_w_key(w, "per_tile");
  json_w_array(w);
  for (size_t k = 0; k < nt; k++) {
    const tile_variant *tv = &tiles[k].v[v];
    if (!tv->scored) continue;
    json_w_object(w);
    json_w_key(w, "tile");
    json_w_array(w);
    json_w_int(w, tiles[k].i);
    json_w_int(w, tiles[k].j);
    json_w_array_end(w);
    json_w_kv_num(w, "S", tv->score.S);
    json_w_kv_num(w, "mse", tv->score.mse);
    json_w_kv_num(w, "energy", tv->score.energy);
    json_w_kv_num(w, "lambda_energy", tv->score.lambda * tv->score.energy);
    json_w_kv_int(w, "cells", (long long)tv->score.cells);
    json_w_object_end(w);
  }
  json_w_array_end(w);
  top_lines_json(w, tiles, nt, v, xy_metres, sc);
  json_w_object_end(w);
}

/* ---- the steps of a preview ---- */

/* A preview as it goes: each step below reads what the ones before it made. */
typedef struct preview_state {
  serve_job *job;
  preview_request *req;
  tile_out tiles[9];
  size_t nt;
  int uc0, uc1, ur0, ur1; /* the tiles' union (samples of the input's grid, inclusive) */
  int wc0, wr0, wc1, wr1; /* the window read: the union and the smoothing radius */
  int threads;
  run_ctx c;
  ih_raster win;
  char *png;              /* the hillshade's data URL */
  double bounds[4];       /* its south, west, north, east */
  size_t nfeat, nvert, nindex, nbase; /* what the GeoJSON holds */
  double t0, t_read, t_tiles, t_shade, t_json; /* ms */
  int res_auto;          /* res was auto: chosen from the lidar's density */
  double density;        /* then: ground points per m² of covered area */
  preview_layers layers; /* with req->layers: the base map's layers */
  char layers_error[IH_ERROR_MAX]; /* why they are missing ("" when they are not) */
  double t_layers;       /* ms */
  int layers_cached;     /* the layers came from the cache */
} preview_state;

/* The input has a CRS and a grid at `res`; res auto: from the lidar's ground-point
 * density over the area it covers (dem.h, ih_dem_res_for_density; one pass over the file). */
static ih_status preview_check_input(preview_state *p, ih_error *err) {
  preview_request *req = p->req;
  if (!req->input.crs_wkt)
    return ih_fail(err, IH_ERR_CRS, "%s has no usable CRS: set its EPSG code first",
                   req->input.name);
  if (req->opt.res == IH_DEM_RES_AUTO && req->input.kind == SERVE_LIDAR) {
    ih_dem_options d;
    ih_dem_options_default(&d);
    ih_dem_density dn;
    const char *path = req->input.path;
    ih_status st = ih_dem_density_measure(&path, 1, d.classes, req->input.unit_to_metre,
                                          req->threads, &dn, err);
    if (st) return st;
    req->opt.res = ih_dem_res_for_density(dn.density);
    p->res_auto = 1;
    p->density = dn.density;
  }
  return dem_source_grid(&req->input, req->opt.res, err);
}

/* The tiles (the chosen one and its neighbours), their union, and the window to read: the
 * union and the radius the methods read around a tile. */
static ih_status preview_layout_tiles(preview_state *p, ih_error *err) {
  const preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  const ih_params *o = &req->opt;
  int T = in->tile_px, W = in->width, H = in->height;
  p->uc0 = W, p->uc1 = -1, p->ur0 = H, p->ur1 = -1;
  for (int j = req->tj - 1; j <= req->tj + 1; j++)
    for (int i = req->ti - 1; i <= req->ti + 1; i++) {
      if (i < 0 || j < 0 || i >= in->tiles_x || j >= in->tiles_y) continue;
      tile_out *t = &p->tiles[p->nt++];
      t->i = i, t->j = j;
      t->c0 = i * T, t->c1 = (i + 1) * T < W - 1 ? (i + 1) * T : W - 1;
      t->r0 = j * T, t->r1 = (j + 1) * T < H - 1 ? (j + 1) * T : H - 1;
      if (t->c0 < p->uc0) p->uc0 = t->c0;
      if (t->c1 > p->uc1) p->uc1 = t->c1;
      if (t->r0 < p->ur0) p->ur0 = t->r0;
      if (t->r1 > p->ur1) p->ur1 = t->r1;
    }
  ih_smooth_options so;
  ih_smooth_options_default(&so);
  so.iterations = o->iterations;
  int any_method = o->method != IH_METHOD_RAW || (req->compare && req->cmp.method != IH_METHOD_RAW);
  if (req->compare && req->cmp.iterations > so.iterations) so.iterations = req->cmp.iterations;
  int radius = (any_method ? ih_smooth_radius(&so) : 0) + 1;
  const int smooth_r = radius - 1;
  /* with the layers, the window is also their DEM (preview_layers.h): the union and the
   * margin they need, when that is wider than the smoothing's */
  int lmargin = 0;
  if (req->layers && in->kind == SERVE_LIDAR && in->unit_to_metre > 0)
    lmargin = (int)ceil(PREVIEW_LAYERS_MARGIN_M / (fabs(in->gt[1]) * in->unit_to_metre));
  if (lmargin > radius) radius = lmargin;
  p->wc0 = p->uc0 - radius < 0 ? 0 : p->uc0 - radius;
  p->wr0 = p->ur0 - radius < 0 ? 0 : p->ur0 - radius;
  p->wc1 = p->uc1 + radius > W - 1 ? W - 1 : p->uc1 + radius;
  p->wr1 = p->ur1 + radius > H - 1 ? H - 1 : p->ur1 + radius;
  if ((size_t)(p->wc1 - p->wc0 + 1) * (size_t)(p->wr1 - p->wr0 + 1) > MAX_TILE_CELLS)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "the preview window is too large");
  p->c = (run_ctx){.job = p->job, .req = req, .wc0 = p->wc0, .wr0 = p->wr0,
                   .radius = smooth_r, .tiles = p->tiles, .ntiles = p->nt, .total = p->nt + 3};
  pthread_mutex_init(&p->c.mu, NULL);
  return IH_OK;
}

/* The worker threads (at most one a tile). */
static ih_status preview_setup_workers(preview_state *p, ih_error *err) {
  p->threads = ih_threads_resolve(p->req->threads);
  if (p->threads > (int)p->nt) p->threads = (int)p->nt;
  /* The optimiser is the one method whose cost the user sets (its evaluations): in the
   * preview it also stops when the 3 x 3 area would take more than IH_PREVIEW_OPTIMIZE_S
   * seconds, so that tuning stays live (issue 7: 3 s); the map runs the full budget.
   * The response says so ("optimize_limit_s", for the whole area). */
  p->c.optimize_limit = IH_PREVIEW_OPTIMIZE_S;
  (void)err;
  return IH_OK;
}

/* The DEM of the window: from the cache when the input, `res` and the window are the
 * ones last read, else read (or gridded) and cached. */
static ih_status preview_read_window(preview_state *p, ih_error *err) {
  preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  job_stage(p->job, in->kind == SERVE_LIDAR ? "building the DEM" : "reading");
  char what[160];
  snprintf(what, sizeof what, "window %d,%d,%d,%d", p->wc0, p->wr0, p->wc1, p->wr1);
  char *key = req->cache ? cache_key(in, req->opt.res, what) : NULL;
  int cached = 0;
  if (key) {
    pthread_mutex_lock(&req->cache->mu);
    if (req->cache->win_key && !strcmp(req->cache->win_key, key))
      cached = raster_copy(&req->cache->win, &p->win) == 0;
    pthread_mutex_unlock(&req->cache->mu);
  }
  ih_status st = IH_OK;
  if (!cached) {
    st = dem_source_read(in, p->wc0, p->wr0, p->wc1 - p->wc0 + 1, p->wr1 - p->wr0 + 1,
                         req->opt.res, req->threads, (ih_progress){job_progress, p->job}, &p->win,
                         err);
    ih_raster copy = {0};
    if (st == IH_OK && key && raster_copy(&p->win, &copy) == 0) {
      pthread_mutex_lock(&req->cache->mu);
      free(req->cache->win_key);
      ih_raster_free(&req->cache->win);
      req->cache->win_key = key;
      req->cache->win = copy;
      key = NULL;
      pthread_mutex_unlock(&req->cache->mu);
    }
  }
  free(key);
  if (st == IH_OK && job_progress(p->job, ++p->c.done, p->c.total)) st = IH_ERR_CANCELLED;
  return st;
}

/* The methods (naive and optimize over the whole window first), then each tile's
 * contours and score, on the worker threads. */
static ih_status preview_run_tiles(preview_state *p, ih_error *err) {
  const preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  const ih_raster *win = &p->win;
  run_ctx *c = &p->c;
  c->win = win;
  /* the window's units (geographic: metres per degree at its latitude), once */
  c->units = ih_method_units_of(in->unit_to_metre, win->y0 - 0.5 * win->ny * win->dy);
  const double u = c->units.xy_metres;
  c->res_m = sqrt(win->dx * win->dy) * u;
  c->eps = 0.1 / u;
  job_stage(p->job, req->opt.method == IH_METHOD_RAW && !req->compare ? "contouring and scoring"
                    : "method, contours and score");
  ih_status st = IH_OK;
  for (int v = 0; v < 1 + req->compare && st == IH_OK; v++) st = run_mosaic(c, v, p->threads, err);
  if (st == IH_OK && job_stale(p->job)) st = IH_ERR_CANCELLED;
  int rc = st == IH_OK ? ih_parallel_for(p->nt, p->threads, tile_work, c) : 0;
  for (size_t k = 0; k < p->nt && st == IH_OK; k++)
    if (p->tiles[k].st) {
      st = p->tiles[k].st;
      *err = p->tiles[k].err;
    }
  if (st == IH_OK && rc) st = IH_ERR_CANCELLED;
  return st;
}

/* The hillshade of the raw DEM over the tiles' union (the window has a margin around it)
 * as a PNG in Web Mercator: from the cache when the input, `res` and the tile are the
 * ones last drawn. */
static ih_status preview_hillshade(preview_state *p, ih_error *err) {
  preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  const ih_raster *win = &p->win;
  char what[160];
  snprintf(what, sizeof what, "hillshade %d,%d", req->ti, req->tj);
  char *key = req->cache ? cache_key(in, req->opt.res, what) : NULL;
  int cached = 0;
  if (key) {
    pthread_mutex_lock(&req->cache->mu);
    if (req->cache->png_key && !strcmp(req->cache->png_key, key)) {
      p->png = strdup(req->cache->png);
      memcpy(p->bounds, req->cache->bounds, sizeof p->bounds);
      cached = p->png != NULL;
    }
    pthread_mutex_unlock(&req->cache->mu);
  }
  ih_status st = IH_OK;
  uint8_t *shade = NULL;
  if (!cached) {
    job_stage(p->job, "hillshade");
    shade = malloc(win->nx * win->ny);
    ih_hillshade_options ho;
    ih_hillshade_options_default(&ho);
    ho.threads = p->threads;
    if (in->kind == SERVE_LIDAR) ho.scale = 1; /* z in the CRS's own unit */
    else if (in->unit_to_metre > 0) ho.scale = 1 / in->unit_to_metre; /* DEM z in metres */
    else ho.scale = p->c.res_m / sqrt(win->dx * win->dy);
    st = shade ? ih_hillshade(win, &ho, shade, err) : ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  if (st == IH_OK && !cached) {
    int ux = p->uc0 - p->wc0, uy = p->ur0 - p->wr0;
    int unx = p->uc1 - p->uc0 + 1, uny = p->ur1 - p->ur0 + 1;
    for (int r = 0; r < uny; r++)
      memmove(shade + (size_t)r * unx, shade + (size_t)(uy + r) * win->nx + ux, (size_t)unx);
    /* pixel-is-area: the union's samples as pixels */
    double gt[6] = {win->x0 + ux * win->dx, win->dx, 0, win->y0 - uy * win->dy, 0, -win->dy};
    st = hillshade_png(shade, unx, uny, gt, in->crs_wkt, p->job->id, &p->png, p->bounds, err);
    char *copy = st == IH_OK && key ? strdup(p->png) : NULL;
    if (copy) {
      pthread_mutex_lock(&req->cache->mu);
      free(req->cache->png_key);
      free(req->cache->png);
      req->cache->png_key = key;
      req->cache->png = copy;
      memcpy(req->cache->bounds, p->bounds, sizeof p->bounds);
      key = NULL;
      pthread_mutex_unlock(&req->cache->mu);
    }
  }
  free(key);
  free(shade);
  if (st == IH_OK && job_progress(p->job, ++p->c.done, p->c.total)) st = IH_ERR_CANCELLED;
  return st;
}

/* The contours of the tiles are blanked where the layers' map run draws none (water). */
static void set_blank(preview_state *p) {
  const ih_raster *b = &p->layers.blank;
  if (!b->z || !(b->dx > 0)) return;
  p->c.blank = b;
  p->c.blank_c0 = lround((p->win.x0 - b->x0) / b->dx);
  p->c.blank_r0 = lround((b->y0 - p->win.y0) / b->dy);
}

/* The base map's layers of the tiles' union (preview_layers.h): their failure is reported
 * beside the contours ("layers_error"), a cancel cancels the preview. */
static ih_status preview_base_layers(preview_state *p, ih_error *err) {
  const preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  job_stage(p->job, "base map layers");
  /* the union of the tiles' samples as an area of the input's grid (north-up) */
  const double *gt = in->gt;
  double xa = gt[0] + p->uc0 * gt[1], xb = gt[0] + (p->uc1 + 1) * gt[1];
  double ya = gt[3] + p->ur0 * gt[5], yb = gt[3] + (p->ur1 + 1) * gt[5];
  double box[4] = {xa < xb ? xa : xb, ya < yb ? ya : yb, xa < xb ? xb : xa, ya < yb ? yb : ya};
  /* the cache's key: the input, res, the tile and the options the layers depend on */
  char what[4096];
  int at = snprintf(what, sizeof what, "layers %d,%d", req->ti, req->tj);
  for (size_t k = 0; k < ih_param_count() && at > 0 && (size_t)at < sizeof what - 200; k++) {
    const ih_param_desc *d = ih_param_at(k);
    if (!strcmp(ih_param_group(d), "contours")) continue;
    char v[128];
    ih_param_format(&req->opt, d, v, sizeof v);
    at += snprintf(what + at, sizeof what - (size_t)at, "|%s=%s", d->name, v);
  }
  char *key = req->cache ? cache_key(in, req->opt.res, what) : NULL;
  int cached = 0;
  if (key) {
    pthread_mutex_lock(&req->cache->mu);
    if (req->cache->layers_key && !strcmp(req->cache->layers_key, key))
      cached = preview_layers_copy(&req->cache->layers, &p->layers) == 0;
    pthread_mutex_unlock(&req->cache->mu);
  }
  if (cached) {
    free(key);
    p->layers_cached = 1;
    set_blank(p);
    return IH_OK;
  }
  ih_error e = {0};
  ih_status st = preview_layers_run(p->job, in, &req->opt, box, &p->win,
                                    p->threads < 1 ? 1 : ih_threads_resolve(req->threads), req->wmm,
                                    req->declination, &p->layers, &e);
  preview_layers copy;
  if (!st && key && preview_layers_copy(&p->layers, &copy) == 0) {
    pthread_mutex_lock(&req->cache->mu);
    free(req->cache->layers_key);
    preview_layers_free(&req->cache->layers);
    req->cache->layers_key = key;
    req->cache->layers = copy;
    key = NULL;
    pthread_mutex_unlock(&req->cache->mu);
  }
  free(key);
  if (st == IH_ERR_CANCELLED) {
    *err = e;
    return st;
  }
  if (st) snprintf(p->layers_error, sizeof p->layers_error, "%s", e.message);
  else set_blank(p);
  (void)err;
  return IH_OK;
}

/* The result's body, up to its "stats": the tiles, the contours (and the base map's and
 * the compared method's) in EPSG:4326, the hillshade, the scores. */
static ih_status preview_write_result(preview_state *p, json_w *w, ih_error *err) {
  const preview_request *req = p->req;
  const serve_snapshot *in = &req->input;
  const ih_params *o = &req->opt;
  const tile_out *tiles = p->tiles;
  size_t nt = p->nt, nbv = 0, nbi = 0;
  job_stage(p->job, "writing");
  ih_crs *crs = NULL, *wgs = NULL;
  ih_crs_transformer *tr = NULL;
  ih_status st = ih_crs_from_user_string(in->crs_wkt, &crs, err);
  if (st == IH_OK) st = ih_crs_from_user_string("EPSG:4326", &wgs, err);
  if (st == IH_OK) st = ih_crs_transformer_new(crs, wgs, &tr, err);
  ih_crs_free(wgs);
  if (st == IH_OK) {
    json_w_object(w);
    json_w_kv_int(w, "file", (long long)req->file);
    json_w_kv_str(w, "name", in->name);
    json_w_key(w, "tile");
    json_w_int_pair(w, req->ti, req->tj);
    json_w_key(w, "tiles");
    json_w_array(w);
    for (size_t k = 0; k < nt; k++) json_w_int_pair(w, tiles[k].i, tiles[k].j);
    json_w_array_end(w);
    json_w_kv_str(w, "method", ih_method_name(o->method));
    json_w_kv_num(w, "interval", o->interval);
    if (in->kind == SERVE_LIDAR) { /* the DEM's cells, and whether the density chose them */
      json_w_kv_num(w, "res_m", o->res);
      json_w_kv_bool(w, "res_auto", p->res_auto);
      if (p->res_auto) json_w_kv_num(w, "density", p->density);
    }
    json_w_kv_int(w, "index_every", INDEX_EVERY);
    json_w_key(w, "contours");
    st = collection_json(w, tiles, nt, 0, tr, p->c.method_units[0].score.interval, &p->nfeat,
                         &p->nvert, &p->nindex, err); /* levels in z's unit */
    json_w_key(w, "basemap");
    if (o->basemap > 0 && st == IH_OK)
      st = collection_json(w, tiles, nt, -1, tr, o->basemap / p->c.units.z_metres, &p->nbase, &nbv,
                           &nbi, err);
    else
      json_w_null(w);
    json_w_key(w, "hillshade");
    json_w_object(w);
    json_w_kv_str(w, "url", p->png);
    json_w_key(w, "bounds"); /* Leaflet's [[south, west], [north, east]] */
    json_w_array(w);
    json_w_array(w);
    json_w_fixed(w, p->bounds[0], 8);
    json_w_fixed(w, p->bounds[1], 8);
    json_w_array_end(w);
    json_w_array(w);
    json_w_fixed(w, p->bounds[2], 8);
    json_w_fixed(w, p->bounds[3], 8);
    json_w_array_end(w);
    json_w_array_end(w);
    json_w_object_end(w);
    json_w_key(w, "score");
    score_json(w, tiles, nt, 0, o, p->c.units.xy_metres, &p->c.method_units[0].score);
    json_w_key(w, "compare");
    if (req->compare) {
      size_t cf = 0, cv = 0, ci = 0;
      json_w_object(w);
      json_w_kv_str(w, "method", ih_method_name(req->cmp.method));
      json_w_kv_num(w, "interval", req->cmp.interval);
      json_w_key(w, "score");
      score_json(w, tiles, nt, 1, &req->cmp, p->c.units.xy_metres, &p->c.method_units[1].score);
      json_w_key(w, "contours");
      if (st == IH_OK)
        st = collection_json(w, tiles, nt, 1, tr, p->c.method_units[1].score.interval, &cf, &cv, &ci,
                             err);
      json_w_kv_int(w, "features", (long long)cf);
      json_w_object_end(w);
    } else {
      json_w_null(w);
    }
    json_w_key(w, "layers");
    if (p->layers.json) json_w_raw(w, p->layers.json, strlen(p->layers.json));
    else json_w_null(w);
    if (p->layers_error[0]) json_w_kv_str(w, "layers_error", p->layers_error);
    if (p->layers.note[0]) json_w_kv_str(w, "layers_note", p->layers.note);
    if (req->layers) json_w_kv_bool(w, "layers_cached", p->layers_cached);
    if (p->layers.json) { /* magnetic north (the area patterns turn with it), the DEM reused */
      json_w_kv_num(w, "layers_declination", p->layers.declination);
      json_w_kv_bool(w, "layers_dem_reused", p->layers.dem_reused);
      json_w_kv_int(w, "layers_scale", o->scale);
    }
    options_applied(w, o, in->kind == SERVE_DEM, req->layers);
    json_w_kv_str(w, "command", req->command);
  }
  ih_crs_transformer_free(tr);
  ih_crs_free(crs);
  return st;
}

/* The result's "stats" (sizes, threads, the time of each step), closing the body. */
static void preview_write_stats(const preview_state *p, json_w *w) {
  json_w_key(w, "stats");
  json_w_object(w);
  json_w_kv_int(w, "features", (long long)p->nfeat);
  json_w_kv_int(w, "index_features", (long long)p->nindex);
  json_w_kv_int(w, "vertices", (long long)p->nvert);
  json_w_kv_int(w, "basemap_features", (long long)p->nbase);
  json_w_kv_int(w, "cells", (long long)((p->uc1 - p->uc0 + 1) * (long long)(p->ur1 - p->ur0 + 1)));
  json_w_kv_int(w, "threads", p->threads);
  json_w_kv_num(w, "optimize_limit_s", p->c.optimize_limit);
  json_w_key(w, "ms");
  json_w_object(w);
  json_w_kv_fixed(w, "read", p->t_read - p->t0, 1);
  json_w_kv_fixed(w, "layers", p->t_layers - p->t_read, 1);
  json_w_kv_fixed(w, "tiles", p->t_tiles - p->t_layers, 1);
  json_w_kv_fixed(w, "hillshade", p->t_shade - p->t_tiles, 1);
  json_w_kv_fixed(w, "geojson", p->t_json - p->t_shade, 1);
  json_w_object_end(w);
  json_w_key(w, "layer_features");
  json_w_object(w);
  for (int k = 0; p->layers.json && k < PREVIEW_LAYERS; k++)
    json_w_kv_int(w, preview_layer_names[k], (long long)p->layers.count[k]);
  json_w_object_end(w);
  json_w_object_end(w);
  json_w_object_end(w);
}

/* Serialise the result and send it (unless the job went stale meanwhile). */
static ih_status preview_send_result(preview_state *p, ih_error *err) {
  json_w w;
  json_w_init(&w);
  ih_status st = preview_write_result(p, &w, err);
  p->t_json = 1e3 * ih_now_seconds();
  char *text = NULL;
  if (st == IH_OK) {
    preview_write_stats(p, &w);
    if (!(text = json_w_take(&w, NULL)))
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory writing the preview");
  }
  if (st == IH_OK && !job_stale(p->job)) {
    job_progress(p->job, p->c.total, p->c.total);
    job_event(p->job, "result", text);
  }
  free(text);
  json_w_free(&w);
  return st;
}

static void preview_state_free(preview_state *p) {
  free(p->png);
  preview_layers_free(&p->layers);
  ih_raster_free(&p->win);
  for (size_t k = 0; k < p->nt; k++) {
    ih_contour_set_free(&p->tiles[k].v[0].set);
    ih_contour_set_free(&p->tiles[k].v[1].set);
    ih_contour_set_free(&p->tiles[k].base);
  }
  for (int v = 0; v < 2; v++) free(p->c.mosaic_A[v]), free(p->c.mosaic_w[v]);
  if (p->c.total) pthread_mutex_destroy(&p->c.mu); /* set up with the tiles */
}

void preview_run(serve_job *job, void *arg) {
  preview_state p = {.job = job, .req = arg, .t0 = 1e3 * ih_now_seconds()};
  ih_error err = {0};
  ih_status st = preview_check_input(&p, &err);
  if (!st) st = preview_layout_tiles(&p, &err);
  if (!st) st = preview_setup_workers(&p, &err);
  if (!st) st = preview_read_window(&p, &err);
  p.t_read = 1e3 * ih_now_seconds();
  /* the layers before the contours: their map run takes the window as its DEM and says
   * where the contours are blanked (water) */
  if (!st && p.req->layers) st = preview_base_layers(&p, &err);
  p.t_layers = 1e3 * ih_now_seconds();
  if (!st) st = preview_run_tiles(&p, &err);
  p.t_tiles = 1e3 * ih_now_seconds();
  if (!st) st = preview_hillshade(&p, &err);
  p.t_shade = 1e3 * ih_now_seconds();
  if (!st) st = preview_send_result(&p, &err);
  if (st && st != IH_ERR_CANCELLED && !job_stale(job)) job_send_error(job, &err);
  preview_state_free(&p);
}
