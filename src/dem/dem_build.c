/* src/dem/dem_build.c: lidar (or rasters) to DEM work units; the plan is described in
 * include/isohyp/dem.h. Steps: open every input and settle one CRS; read each file
 * once into the tile bins (src/dem/point_bins.c); pick the units (all, or those that
 * touch the area polygon); grid them in parallel: integer unit-local coordinates,
 * four IDW ghost corners (src/dem/ghost.c), Delaunay + Sibson Z0 (src/tin/). */
#define _DEFAULT_SOURCE
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem/dem_internal.h"
#include "dem/gap_mask.h"
#include "dem/ghost.h"
#include "dem/point_bins.h"
#include "isohyp/cost.h"
#include "isohyp/crs.h"
#include "isohyp/dem.h"
#include "isohyp/las.h"
#include "isohyp/las_cache.h"
#include "isohyp/tin.h"

void ih_dem_options_default(ih_dem_options *o) {
  memset(o, 0, sizeof *o);
  o->res = IH_DEM_RES_AUTO;
  o->tile_cells = 256;
  o->overlap = 14.0;
  o->margin = 10.0;
  o->max_gap = 10.0;
  o->classes[2] = o->classes[9] = 1;
  o->memory_budget = (size_t)256 << 20;
}

int ih_dem_parse_classes(const char *list, uint8_t classes[256]) {
  uint8_t c[256] = {0};
  const char *p = list;
  int n = 0;
  while (*p) {
    char *end;
    long v = strtol(p, &end, 10);
    if (end == p || v < 0 || v > 255) return -1;
    c[v] = 1;
    n++;
    p = end;
    if (*p == ',') p++;
    else if (*p) return -1;
  }
  if (!n) return -1;
  memcpy(classes, c, 256);
  return 0;
}

void ih_dem_summary_free(ih_dem_summary *s) {
  if (!s) return;
  free(s->crs_wkt);
  s->crs_wkt = NULL;
}

static void add_warning(ih_dem_summary *s, const char *fmt, const char *a) {
  size_t len = strlen(s->warnings);
  if (len + 2 >= sizeof s->warnings) return;
  snprintf(s->warnings + len, sizeof s->warnings - len, fmt, a);
  len = strlen(s->warnings);
  if (len + 1 < sizeof s->warnings) strcat(s->warnings, "\n");
}

/* ---- the CRS of all inputs ---------------------------------------------------------- */

static ih_status settle_crs(ih_las_reader **readers, size_t n, const char *const *inputs,
                            const ih_dem_options *o, ih_crs **out, ih_dem_summary *s,
                            ih_error *err) {
  *out = NULL;
  if (o->crs) {
    ih_status st = ih_crs_from_user_string(o->crs, out, err);
    if (st) return ih_error_prefix(err, "--crs %s: ", o->crs);
    return IH_OK;
  }
  ih_crs *chosen = NULL;
  size_t chosen_from = 0;
  for (size_t k = 0; k < n; k++) {
    ih_crs *c = NULL;
    char warn[1024] = "";
    ih_status st = ih_crs_from_las(ih_las_get_header(readers[k]), inputs[k], &c, warn, sizeof warn, err);
    if (st) {
      ih_crs_free(chosen);
      return st;
    }
    if (warn[0]) add_warning(s, "%s", warn);
    if (!c) continue;
    if (!chosen) {
      chosen = c;
      chosen_from = k;
    } else {
      int same = ih_crs_equivalent(chosen, c);
      char a[256], b[256];
      ih_crs_describe(chosen, a, sizeof a);
      ih_crs_describe(c, b, sizeof b);
      ih_crs_free(c);
      if (!same) {
        ih_crs_free(chosen);
        return ih_fail(err, IH_ERR_CRS, "%s has CRS %s but %s has %s: give --crs to say which is right",
                       inputs[chosen_from], a, inputs[k], b);
      }
    }
  }
  *out = chosen;
  return IH_OK;
}

/* ---- reading the points into bins --------------------------------------------------- */

/* One block of a file's points into the bins (ih_las_stream's callback: a map run's
 * point cache serves it when it holds the file). */
typedef struct read_pass {
  const char *path;
  const ih_dem_options *o;
  ih_bins *bins;
  ih_bin_point *pts;
  uint64_t *done, total;
  ih_dem_summary *s;
} read_pass;

static ih_status read_block(void *user, const ih_point *pt, size_t got, ih_error *err) {
  read_pass *rp = user;
  const ih_dem_options *o = rp->o;
  size_t m = 0;
  for (size_t i = 0; i < got; i++) {
    const ih_point *p = &pt[i];
    if (!o->classes[p->classification]) continue;
    if (!isfinite(p->x) || !isfinite(p->y) || !isfinite(p->z) || fabs(p->z) > 1e7)
      return ih_fail(err, IH_ERR_FORMAT, "%s: point %" PRIu64 " has absurd coordinates (%g, %g, %g)",
                     rp->path, *rp->done + i, p->x, p->y, p->z);
    rp->pts[m++] = (ih_bin_point){p->x, p->y, p->z};
  }
  ih_status st = ih__bins_add(rp->bins, rp->pts, m, err);
  if (st) {
    ih_error_prefix(err, "%s: ", rp->path);
    return st;
  }
  rp->s->points_read += m;
  *rp->done += got;
  if (o->progress_read.fn && o->progress_read.fn(o->progress_read.user, *rp->done, rp->total))
    return ih_fail(err, IH_ERR_CANCELLED, "cancelled");
  return IH_OK;
}

static ih_status read_points(const char *path, const ih_las_open_options *lo, const ih_dem_options *o,
                             ih_bins *bins, uint64_t *done, uint64_t total, ih_dem_summary *s,
                             ih_error *err) {
  ih_bin_point *pts = malloc((size_t)IH_LAS_CACHE_BLOCK * sizeof *pts);
  if (!pts) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  read_pass rp = {path, o, bins, pts, done, total, s};
  ih_status st = ih_las_stream(path, lo, read_block, &rp, err);
  free(pts);
  return st;
}

/* What gridding one unit holds: per raster cell the raster (4 bytes) and the gap and hull
 * masks' scratch; per point its bin copy, the integer coordinates and the triangulation
 * (dem.h: about 150 bytes a point). */
#define DEM_BYTES_PER_UNIT_CELL 16.0
#define DEM_BYTES_PER_POINT 150.0

/* ---- gridding the units ------------------------------------------------------------- */

typedef struct grid_job {
  const ih_dem_options *o;
  const ih_dem_callbacks *cb;
  void *user;
  ih_bins *bins;
  const ih_tile_key *keys;
  size_t n_keys;
  double T, ov, margin, res;  /* CRS units */
  size_t cells, core;         /* raster side, core side (cells) */
  double quantum;             /* integer unit of the tin coordinates */
  double max_gap;             /* cells farther than this from a point are NaN */
  const char *crs_wkt;
  pthread_mutex_t lock;       /* the sink, progress and the summary */
  uint64_t done;
  ih_dem_summary *s;
  ih_error *errs;             /* one per worker */
  uint64_t skipped;
  char first_skip[256];
} grid_job;

static int all_collinear(const ih_bin_point *p, size_t n) {
  if (n < 3) return 1;
  size_t b = 1;
  while (b < n && p[b].x == p[0].x && p[b].y == p[0].y) b++;
  for (size_t k = b + 1; k < n; k++) {
    double cr = (p[b].x - p[0].x) * (p[k].y - p[0].y) - (p[b].y - p[0].y) * (p[k].x - p[0].x);
    if (cr != 0.0) return 0;
  }
  return 1;
}

/* Cells for which a ghost corner is a natural neighbour take part of their value from
 * the ghost: set them to NaN (units disagree there). A ghost is a natural neighbour of q
 * exactly when q lies inside the circumcircle of a triangle incident to it. Cells are
 * tested in the unit's integer frame (cell (x, y) at gx0 + x·gd, gy0 - y·gd). */
static void mask_ghost_influence(const ih_tin *tin, size_t n_real, ih_raster *r, double gx0,
                                 double gy0, double gd) {
  size_t nt = ih_tin_triangle_count(tin);
  for (size_t t = 0; t < nt; t++) {
    int32_t v[3];
    ih_tin_triangle(tin, t, v, NULL);
    int ghost = 0;
    double px[3], py[3];
    for (int k = 0; k < 3; k++) {
      int32_t xi, yi;
      ih_tin_site(tin, (size_t)v[k], &xi, &yi, NULL);
      px[k] = xi;
      py[k] = yi;
      if (ih_tin_site_input(tin, (size_t)v[k]) >= n_real) ghost = 1;
    }
    if (!ghost) continue;
    double ax = px[0], ay = py[0], bx = px[1] - ax, by = py[1] - ay, cx = px[2] - ax, cy = py[2] - ay;
    double d = 2 * (bx * cy - by * cx);
    if (d == 0) continue;
    double ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d;
    double uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d;
    double rr = ux * ux + uy * uy, rad = sqrt(rr);
    ux += ax;
    uy += ay;
    long x0 = (long)floor((ux - rad - gx0) / gd), x1 = (long)ceil((ux + rad - gx0) / gd);
    long y0 = (long)floor((gy0 - (uy + rad)) / gd), y1 = (long)ceil((gy0 - (uy - rad)) / gd);
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 >= (long)r->nx) x1 = (long)r->nx - 1;
    if (y1 >= (long)r->ny) y1 = (long)r->ny - 1;
    for (long y = y0; y <= y1; y++)
      for (long x = x0; x <= x1; x++) {
        double qx = gx0 + x * gd - ux, qy = gy0 - y * gd - uy;
        if (qx * qx + qy * qy < rr * (1 + 1e-12)) r->z[(size_t)y * r->nx + (size_t)x] = NAN;
      }
  }
}

static void note_skip(grid_job *job, const ih_tile_key *k, const char *why) {
  pthread_mutex_lock(&job->lock);
  if (!job->skipped++)
    snprintf(job->first_skip, sizeof job->first_skip, "tile %d,%d: %s", (int)k->i, (int)k->j, why);
  pthread_mutex_unlock(&job->lock);
}

static int grid_one(void *ctx, size_t item, int worker) {
  grid_job *job = ctx;
  ih_error *err = &job->errs[worker];
  const ih_tile_key *k = &job->keys[item];
  ih_bin_point *pts = NULL;
  size_t n = 0;
  int32_t *xi = NULL, *yi = NULL;
  double *zi = NULL;
  ih_tin *tin = NULL;
  ih_tin_query *query = NULL;
  ih_raster r = {0};
  ih_status st = ih__bins_take(job->bins, *k, &pts, &n, err);
  if (st) goto done;
  /* the real points inside the tile core: a unit needs three, not all on a line */
  double cx0 = k->i * job->T, cy0 = k->j * job->T;
  size_t in_core = 0;
  for (size_t q = 0; q < n; q++)
    if (pts[q].x >= cx0 && pts[q].x < cx0 + job->T && pts[q].y >= cy0 && pts[q].y < cy0 + job->T) in_core++;
  if (in_core == 0) goto done; /* only overlap points: the neighbour's core has them */
  if (in_core < 3 || all_collinear(pts, n)) {
    note_skip(job, k, in_core < 3 ? "fewer than 3 points of the chosen classes" : "all points on one line");
    goto done;
  }
  /* unit point extent and its integer frame */
  double ux0 = cx0 - job->ov - job->margin, uy0 = cy0 - job->ov - job->margin;
  double ux1 = cx0 + job->T + job->ov + job->margin, uy1 = cy0 + job->T + job->ov + job->margin;
  ih_bin_point ghosts[4];
  ih__ghost_corners(pts, n, ux0, uy0, ux1, uy1, ghosts);
  size_t m = n + 4;
  xi = malloc(m * sizeof *xi);
  yi = malloc(m * sizeof *yi);
  zi = malloc(m * sizeof *zi);
  if (!xi || !yi || !zi) {
    st = ih_fail(err, IH_ERR_NOMEM, "tile %d,%d: out of memory for %zu points", (int)k->i, (int)k->j, n);
    goto done;
  }
  const double q = job->quantum;
  for (size_t a = 0; a < n; a++) {
    xi[a] = (int32_t)llround((pts[a].x - ux0) / q);
    yi[a] = (int32_t)llround((pts[a].y - uy0) / q);
    zi[a] = pts[a].z;
  }
  for (int c = 0; c < 4; c++) {
    xi[n + c] = (int32_t)llround((ghosts[c].x - ux0) / q);
    yi[n + c] = (int32_t)llround((ghosts[c].y - uy0) / q);
    zi[n + c] = ghosts[c].z;
  }
  ih_tin_options to = {.duplicates = IH_TIN_DUP_LOWEST_Z};
  st = ih_tin_build(m, xi, yi, zi, &to, &tin, err);
  if (st) {
    ih_error_prefix(err, "tile %d,%d: ", (int)k->i, (int)k->j);
    goto done;
  }
  /* the unit's raster: tile + overlap, north-up */
  double rx0 = cx0 - job->ov, ry1 = cy0 + job->T + job->ov;
  st = ih_raster_alloc(&r, job->cells, job->cells, rx0, ry1, job->res, job->res, job->crs_wkt, err);
  if (st) goto done;
  const double gx0 = (rx0 + 0.5 * job->res - ux0) / q, gy0 = (ry1 - 0.5 * job->res - uy0) / q,
               gd = job->res / q;
  if (job->max_gap > 0) {
    /* masks first (NaN = leave out), then Z0 at the cells that remain */
    for (size_t c = 0; c < r.nx * r.ny; c++) r.z[c] = 0.0f;
    mask_ghost_influence(tin, n, &r, gx0, gy0, gd);
    if (ih__gap_mask(&r, pts, n, job->max_gap) == (size_t)-1 || ih__hull_mask(&r, pts, n) == (size_t)-1) {
      st = ih_fail(err, IH_ERR_NOMEM, "tile %d,%d: out of memory", (int)k->i, (int)k->j);
      goto done;
    }
    st = ih_tin_query_new(tin, &query, err);
    for (size_t y = 0; y < r.ny && !st; y++)
      for (size_t x0 = 0; x0 < r.nx && !st; x0++) {
        size_t x = (y & 1) ? r.nx - 1 - x0 : x0; /* serpentine: each walk starts next door */
        float *v = &r.z[y * r.nx + x];
        if (isnan(*v)) continue;
        double z;
        st = ih_tin_z0(query, gx0 + x * gd, gy0 - y * gd, &z, err);
        *v = (float)z;
      }
  } else {
    size_t outside = 0;
    st = ih_tin_grid_z0(tin, gx0, gy0, gd, -gd, job->cells, job->cells, r.z, &outside, err);
    if (!st && outside)
      st = ih_fail(err, IH_ERR_FORMAT, "%zu cells outside the triangulation despite the ghost corners", outside);
  }
  if (st) {
    ih_error_prefix(err, "tile %d,%d: ", (int)k->i, (int)k->j);
    goto done;
  }
  ih_dem_tile tile = {.i = k->i, .j = k->j, .raster = &r, .core_x0 = (job->cells - job->core) / 2,
                      .core_y0 = (job->cells - job->core) / 2, .core_n = job->core,
                      .points = ih_tin_site_count(tin) - 4};
  pthread_mutex_lock(&job->lock);
  st = job->cb && job->cb->tile ? job->cb->tile(job->user, &tile, err) : IH_OK;
  job->s->tiles++;
  job->done++;
  if (!st && job->o->progress_grid.fn &&
      job->o->progress_grid.fn(job->o->progress_grid.user, job->done, job->n_keys))
    st = ih_fail(err, IH_ERR_CANCELLED, "cancelled");
  pthread_mutex_unlock(&job->lock);
done:
  ih_raster_free(&r);
  ih_tin_query_free(query);
  ih_tin_free(tin);
  free(xi);
  free(yi);
  free(zi);
  free(pts);
  return st != IH_OK;
}

/* ---- the whole run ------------------------------------------------------------------ */

static ih_status build_lidar(const char *const *inputs, size_t n_inputs, const ih_dem_options *o,
                             const ih_dem_callbacks *cb, void *user, ih_dem_summary *s,
                             ih_error *err) {
  ih_las_reader **readers = calloc(n_inputs, sizeof *readers);
  ih_crs *crs = NULL;
  ih_bins *bins = NULL;
  ih_tile_key *keys = NULL;
  size_t n_keys = 0;
  ih_status st = IH_OK;
  if (!readers) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_INTENSITY | IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA |
                                    IH_SKIP_POINT_SOURCE | IH_SKIP_GPS_TIME | IH_SKIP_RGB |
                                    IH_SKIP_NIR | IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET};
  uint64_t total = 0;
  double min_scale = 1e9;
  for (size_t k = 0; k < n_inputs && !st; k++) {
    st = ih_las_open(inputs[k], &lo, &readers[k], err);
    if (st) break;
    const ih_las_header *h = ih_las_get_header(readers[k]);
    total += h->point_count;
    if (h->scale[0] < min_scale) min_scale = fabs(h->scale[0]);
    if (h->scale[1] < min_scale) min_scale = fabs(h->scale[1]);
  }
  if (!st) st = settle_crs(readers, n_inputs, inputs, o, &crs, s, err);
  if (st) goto out;
  double u2m = 1.0;
  if (crs) {
    if (ih_crs_is_geographic(crs)) {
      st = ih_fail(err, IH_ERR_CRS, "%s: the CRS %s is geographic (degrees): a DEM needs a projected CRS; "
                   "give the right one with --crs", inputs[0], ih_crs_name(crs));
      goto out;
    }
    if (ih_crs_unit_to_metre(crs) > 0) u2m = ih_crs_unit_to_metre(crs);
    snprintf(s->unit_name, sizeof s->unit_name, "%s", ih_crs_unit_name(crs));
    if (ih_crs_wkt(crs)) s->crs_wkt = strdup(ih_crs_wkt(crs));
  } else {
    snprintf(s->unit_name, sizeof s->unit_name, "metre (assumed)");
    add_warning(s, "%s", "no input has a CRS: the DEM is written without one (give --crs EPSG:nnnn)");
  }
  s->unit_to_metre = u2m;
  /* a map run's point cache (las_cache.h), with an area: keep only the points that this
   * DEM's read box below can hold for the coarsest cells res auto may choose (its tiles
   * T wide, the margin raised to at most half a tile), which also holds every grid pass
   * over those tiles; the density measure before it still sees the whole file */
  ih_las_cache *pc = ih_las_cache_current();
  if (pc) {
    ih_dem_area *a0 = NULL;
    if ((st = ih__dem_area_open(o, &a0, err))) goto out;
    if (a0) {
      double e[4], R = o->res == IH_DEM_RES_AUTO ? fmax(IH_DEM_RES_MAX_AUTO, o->res) : o->res;
      double T = R * o->tile_cells, w = (T + o->overlap + fmax(o->margin, 0.5 * T) + 4 * R) / u2m;
      ih__dem_area_envelope(a0, e);
      ih__dem_area_free(a0);
      const double lim[4] = {e[0] - w, e[1] - w, e[2] + w, e[3] + w};
      ih_las_cache_limit(pc, lim);
    }
  }
  /* no cell size given: from the points' density over the area they cover (density.c) */
  ih_dem_options chosen;
  if (o->res == IH_DEM_RES_AUTO) {
    ih_dem_density dn;
    if ((st = ih_dem_density_measure(inputs, n_inputs, o->classes, u2m, o->threads, &dn, err)))
      goto out;
    chosen = *o;
    chosen.res = ih_dem_res_for_density(dn.density);
    /* and a gap wider than twice the point spacing (density.c): a survey sparser than
     * 0.04 points/m² is not gap between its points */
    double gap = ih_dem_gap_for_density(dn.density);
    double room = 0.5 * 0.99 * chosen.res * chosen.tile_cells - chosen.overlap; /* dem.h */
    if (gap > room) gap = room;
    if (chosen.max_gap > 0 && gap > chosen.max_gap) {
      chosen.max_gap = gap;
      if (chosen.margin < gap) chosen.margin = gap;
    }
    o = &chosen;
    s->density_measured = s->res_auto = 1;
    s->density = dn.density;
    s->covered_m2 = dn.covered_m2;
  }
  s->res_m = o->res;
  s->tile_cells = o->tile_cells;
  s->res_units = o->res / u2m;
  s->tile_size_units = s->res_units * o->tile_cells;
  s->overlap_units = s->res_units * ceil(o->overlap / o->res); /* whole cells */
  double margin_units = o->margin / u2m;
  ih_bins_options bo = {.origin_x = 0, .origin_y = 0, .tile_size = s->tile_size_units,
                        .overlap = s->overlap_units + margin_units,
                        .memory_budget = o->memory_budget, .temp_dir = o->temp_dir};
  st = ih__bins_new(&bo, &bins, err);
  if (st) goto out;
  /* an area: read only the points that the tiles touching it gather (the box of those
   * tiles, as the selection below computes them, widened by the bins' overlap and a cell),
   * so a unit of a region's plan does not bin the whole of a large file */
  ih_dem_area *area = NULL;
  int restricted = 0;
  st = ih__dem_area_open(o, &area, err);
  if (st) goto out;
  if (area) {
    restricted = 1;
    double e[4], T = s->tile_size_units, w = bo.overlap + s->res_units, box[4];
    ih__dem_area_envelope(area, e);
    ih__dem_area_free(area);
    area = NULL;
    for (int a = 0; a < 2; a++) {
      double i0 = floor(e[a] / T) - 1, i1 = floor(e[a + 2] / T) + 1;
      while (i0 * T + T < e[a]) i0++;  /* the first tile whose [x0, x0 + T] reaches the box */
      while (i1 * T > e[a + 2]) i1--;  /* the last */
      box[a] = i0 * T - w;
      box[a + 2] = i1 * T + T + w;
    }
    lo.has_bbox = 1;
    memcpy(lo.bbox, box, sizeof lo.bbox);
  }
  uint64_t done = 0;
  for (size_t k = 0; k < n_inputs; k++) {
    ih_las_close(readers[k]);
    readers[k] = NULL;
  }
  for (size_t k = 0; k < n_inputs && !st; k++) st = read_points(inputs[k], &lo, o, bins, &done, total, s, err);
  if (st) goto out;
  s->spilled_bytes = ih__bins_spilled_bytes(bins);
  if (s->points_read == 0 && restricted) {
    st = ih_fail(err, IH_ERR_EMPTY, "%s: the area polygon does not touch the data (no points of the chosen "
                 "classes, default 2 ground, 9 water, within it: is the file classified? --classes)",
                 ih__dem_area_label(o));
    goto out;
  }
  if (s->points_read == 0) {
    st = ih_fail(err, IH_ERR_EMPTY, "%s%s: no points of the chosen classes (default 2 ground, 9 water): "
                 "is the file classified? (--classes)", inputs[0], n_inputs > 1 ? " and the other inputs" : "");
    goto out;
  }
  st = ih__bins_keys(bins, &keys, &n_keys, err);
  if (st) goto out;
  /* keep the units whose tile core touches the area polygon */
  st = ih__dem_area_open(o, &area, err);
  if (st) goto out;
  if (area) {
    size_t kept = 0;
    for (size_t t = 0; t < n_keys; t++) {
      double x0 = keys[t].i * s->tile_size_units, y0 = keys[t].j * s->tile_size_units;
      if (ih__dem_area_touches(area, x0, y0, x0 + s->tile_size_units, y0 + s->tile_size_units))
        keys[kept++] = keys[t];
    }
    ih__dem_area_free(area);
    if (!kept) {
      st = ih_fail(err, IH_ERR_EMPTY, "%s: the area polygon does not touch the data",
                   ih__dem_area_label(o));
      goto out;
    }
    n_keys = kept;
  }
  s->tile_min_i = s->tile_max_i = keys[0].i;
  s->tile_min_j = s->tile_max_j = keys[0].j;
  for (size_t t = 1; t < n_keys; t++) {
    if (keys[t].i < s->tile_min_i) s->tile_min_i = keys[t].i;
    if (keys[t].i > s->tile_max_i) s->tile_max_i = keys[t].i;
    if (keys[t].j < s->tile_min_j) s->tile_min_j = keys[t].j;
    if (keys[t].j > s->tile_max_j) s->tile_max_j = keys[t].j;
  }
  /* grid */
  int threads = ih_threads_resolve(o->threads);
  grid_job job = {.o = o, .cb = cb, .user = user, .bins = bins, .keys = keys, .n_keys = n_keys,
                  .T = s->tile_size_units, .ov = s->overlap_units, .margin = margin_units,
                  .res = s->res_units, .core = (size_t)o->tile_cells,
                  .cells = (size_t)o->tile_cells + 2 * (size_t)llround(s->overlap_units / s->res_units),
                  .crs_wkt = s->crs_wkt, .s = s, .max_gap = o->max_gap / u2m};
  /* bounded work: the plan's memory before the first unit (include/isohyp/cost.h) */
  {
    double units_at_once = threads < (int)n_keys ? threads : (double)n_keys;
    double unit = (double)job.cells * (double)job.cells * DEM_BYTES_PER_UNIT_CELL +
                  (double)ih__bins_point_copies(bins) / (double)n_keys * DEM_BYTES_PER_POINT;
    double need = (double)ih__bins_memory_in_use(bins) + units_at_once * unit;
    char detail[200];
    snprintf(detail, sizeof detail, "%.0f work units at once of %zu x %zu cells at %g m (tile %d + "
             "overlap), %.0f bytes a cell", units_at_once, job.cells, job.cells, o->res,
             o->tile_cells, DEM_BYTES_PER_UNIT_CELL);
    size_t limit = o->memory_limit ? o->memory_limit : ih_cost_memory_budget(0);
    if ((st = ih_cost_check_bytes(need, limit, "the DEM", detail, err))) goto out;
  }
  if (cb && cb->begin && (st = cb->begin(user, s, err))) goto out;
  /* integer unit: the finest input scale, coarsened until a unit spans under 2^29 */
  double span = s->tile_size_units + 2 * (s->overlap_units + margin_units);
  job.quantum = min_scale > 0 ? min_scale : 0.001;
  while (span / job.quantum > (double)(1 << 29)) job.quantum *= 2;
  job.errs = calloc((size_t)threads, sizeof *job.errs);
  if (!job.errs) {
    st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    goto out;
  }
  pthread_mutex_init(&job.lock, NULL);
  int failed = ih_parallel_for(n_keys, threads, grid_one, &job);
  pthread_mutex_destroy(&job.lock);
  if (failed) {
    for (int t = 0; t < threads; t++)
      if (job.errs[t].code) {
        if (err) *err = job.errs[t];
        st = job.errs[t].code;
        break;
      }
    if (!st) st = ih_fail(err, IH_ERR_FORMAT, "gridding failed");
  } else if (s->tiles == 0) {
    st = ih_fail(err, IH_ERR_EMPTY, "%s: no tile could be gridded (%" PRIu64 " points of the chosen classes; %s)",
                 inputs[0], s->points_read, job.first_skip);
  } else if (job.skipped) {
    char w[400];
    snprintf(w, sizeof w, "%" PRIu64 " tiles left empty, e.g. %s", job.skipped, job.first_skip);
    add_warning(s, "%s", w);
  }
  free(job.errs);
out:
  for (size_t k = 0; k < n_inputs; k++) ih_las_close(readers[k]);
  free(readers);
  free(keys);
  ih__bins_free(bins);
  ih_crs_free(crs);
  return st;
}

static int looks_like_las(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return 1; /* let the LAS reader report it */
  char sig[4] = {0};
  size_t n = fread(sig, 1, 4, f);
  fclose(f);
  return n == 4 && memcmp(sig, "LASF", 4) == 0;
}

ih_status ih_dem_build(const char *const *inputs, size_t n_inputs, const ih_dem_options *o,
                       const ih_dem_callbacks *cb, void *user, ih_dem_summary *s, ih_error *err) {
  memset(s, 0, sizeof *s);
  if (n_inputs == 0) return ih_fail(err, IH_ERR_ARG, "no input files");
  if (!(o->res > 0 || o->res == IH_DEM_RES_AUTO) || o->tile_cells < 16 || o->tile_cells > 8192 || !(o->overlap >= 0) ||
      !(o->margin >= 0))
    return ih_fail(err, IH_ERR_ARG, "resolution %g, tile %d cells, overlap %g: out of range", o->res,
                   o->tile_cells, o->overlap);
  if (o->max_gap > o->margin) return ih_fail(err, IH_ERR_ARG, "max gap %g m must not exceed the margin %g m", o->max_gap, o->margin);
  /* (an automatic res is at least IH_DEM_RES_MIN_AUTO) */
  double res_lo = o->res == IH_DEM_RES_AUTO ? IH_DEM_RES_MIN_AUTO : o->res;
  if (o->overlap + o->margin >= 0.5 * res_lo * o->tile_cells)
    return ih_fail(err, IH_ERR_ARG, "overlap %g m + margin %g m must be under half a tile (%g m)",
                   o->overlap, o->margin, 0.5 * res_lo * o->tile_cells);
  size_t rasters = 0;
  for (size_t k = 0; k < n_inputs; k++) rasters += !looks_like_las(inputs[k]);
  if (rasters && rasters != n_inputs)
    return ih_fail(err, IH_ERR_ARG, "mixing lidar and raster inputs is not supported: make the DEM of each kind separately");
  if (rasters) {
    if (o->resample && o->res == IH_DEM_RES_AUTO)
      return ih_fail(err, IH_ERR_ARG, "%s: resampling a raster needs a cell size (--res)", inputs[0]);
    return ih__dem_build_rasters(inputs, n_inputs, o, cb, user, s, err);
  }
  return build_lidar(inputs, n_inputs, o, cb, user, s, err);
}
