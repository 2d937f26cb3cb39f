/* src/carto/carto.c: the cartography stage's driver (thesis A.1, A.2; isohyp/carto.h
 * says what each step does and why). Per line, in order:
 *   1. classify: rings below the minimum area are dropped, rings in the dot range become
 *      dots (knoll or depression from the DEM inside), everything else stays a line; a
 *      ring kept as a line is a depression when the DEM just inside it is lower than
 *      just outside (64 sample pairs along it, a pixel's width apart, majority vote);
 *   2. dots nested in other dots are dropped (a sweep over their bounding boxes);
 *   3. the depression rings that get a slope line are chosen (innermost or all) and the
 *      ring vertex nearest to the lowest DEM pixel inside each is noted;
 *   4. every line (and form-line piece) is fitted with Bezier splines, in parallel, one
 *      workspace per thread;
 *   5. each slope line goes to the point of the fitted curve nearest to the noted vertex,
 *      pointing along the inward normal there;
 *   6. the features are written into one vertex pool.
 * Form lines: the mask and the clipping are in formlines.c; the error rasters come from
 * the caller (the contour score stage is not part of this module).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "carto/carto_internal.h"
#include "isohyp/parallel.h"

const char *ih_carto_code(ih_carto_kind kind) {
  switch (kind) {
  case IH_CARTO_CONTOUR: return "101";
  case IH_CARTO_SLOPE_LINE: return "101.1";
  case IH_CARTO_INDEX_CONTOUR: return "102";
  case IH_CARTO_FORM_LINE: return "103";
  case IH_CARTO_KNOLL: return "109";
  case IH_CARTO_ELONGATED_KNOLL: return "110";
  case IH_CARTO_DEPRESSION: return "111";
  }
  return "?";
}

void ih_carto_options_default(ih_carto_options *o) {
  memset(o, 0, sizeof *o);
  o->knoll_min_area = 10;
  o->knoll_max_area = 160;
  o->elongated_aspect = 1.5;
  o->index_every = 5;
  o->slope_lines = IH_SLOPE_INNERMOST;
  o->bezier_error = 1.0;
  o->corner_angle = 80 * IH_PI / 180;
  o->threads = 1;
  o->form_threshold = 0.5;
  o->form_open_radius = 5;
  o->form_close_radius = 10;
  o->form_min_length = 16.5;
}

void ih_carto_set_free(ih_carto_set *s) {
  if (!s) return;
  free(s->features);
  free(s->pool_);
  memset(s, 0, sizeof *s);
}

enum { R_DROP = 0, R_DOT, R_LINE };

typedef struct linfo {
  int role;
  int verdict;     /* +1 inside higher (knoll), -1 lower (depression), 0 unknown */
  int nested;      /* a dot inside another dot (dropped), or a depression ring with one inside */
  int tick;
  double area, a2;
  double bx0, by0, bx1, by1;
  ih_carto_kind kind;
  double px, py, angle; /* dots */
  double tx, ty;        /* slope line: the ring vertex nearest to the lowest point */
  size_t job;
} linfo;

typedef struct fit_job {
  const double *xy;
  size_t n;
  int closed;
  ih_vbuf out;
  ih_bz_stats st;
} fit_job;

typedef struct fit_ctx {
  fit_job *jobs;
  ih_bz_ws *ws;
  double tol, corner;
} fit_ctx;

static int fit_one(void *ctx, size_t item, int worker) {
  fit_ctx *c = ctx;
  fit_job *j = &c->jobs[item];
  return ih__bz_fit(j->xy, j->n, j->closed, c->tol, c->corner, &c->ws[worker], &j->out, &j->st) ? 1 : 0;
}

/* ---- DEM verdicts ---- */

typedef struct interior {
  const ih_raster *dem;
  double level, sum;
  size_t cnt;
  float zmin;
  size_t imin, jmin;
} interior;

static void acc_pixel(void *ctx, size_t i, size_t j) {
  interior *a = ctx;
  float v = a->dem->z[j * a->dem->nx + i];
  if (ih_raster_missing(a->dem, v)) return;
  a->sum += (double)v - a->level;
  if (!a->cnt || v < a->zmin) a->zmin = v, a->imin = i, a->jmin = j;
  a->cnt++;
}

/* Inside vs just outside, along the ring. */
static int offset_verdict(const ih_raster *dem, const ih_polyline *l, double a2) {
  double h = 0.5 * (dem->dx + dem->dy);
  size_t nseg = l->n - 1, step = nseg > 64 ? nseg / 64 : 1;
  long votes = 0;
  for (size_t k = 0; k < nseg; k += step) {
    const double *p = l->xy + 2 * k;
    double dx = p[2] - p[0], dy = p[3] - p[1], len = hypot(dx, dy);
    if (len == 0) continue;
    double nx = -dy / len, ny = dx / len; /* left normal */
    if (a2 < 0) nx = -nx, ny = -ny;       /* inward */
    double mx = 0.5 * (p[0] + p[2]), my = 0.5 * (p[1] + p[3]);
    double zi = ih__dem_sample(dem, mx + h * nx, my + h * ny);
    double zo = ih__dem_sample(dem, mx - h * nx, my - h * ny);
    if (isnan(zi) || isnan(zo)) continue;
    votes += (zi > zo) - (zi < zo);
  }
  return (votes > 0) - (votes < 0);
}

static void bbox(const ih_polyline *l, linfo *f) {
  f->bx0 = f->bx1 = l->xy[0];
  f->by0 = f->by1 = l->xy[1];
  for (size_t k = 1; k < l->n; k++) {
    double x = l->xy[2 * k], y = l->xy[2 * k + 1];
    if (x < f->bx0) f->bx0 = x;
    if (x > f->bx1) f->bx1 = x;
    if (y < f->by0) f->by0 = y;
    if (y > f->by1) f->by1 = y;
  }
}

/* ---- containment sweeps ---- */

typedef struct sweep_item {
  double x0;
  size_t line;
} sweep_item;

static int cmp_sweep(const void *a, const void *b) {
  const sweep_item *p = a, *q = b;
  if (p->x0 != q->x0) return p->x0 < q->x0 ? -1 : 1;
  return p->line < q->line ? -1 : p->line > q->line;
}

static int inside_of(const ih_contour_set *s, const linfo *li, size_t c, size_t b) {
  const linfo *fc = &li[c], *fb = &li[b];
  if (!(fc->area < fb->area && fc->bx0 >= fb->bx0 && fc->bx1 <= fb->bx1 && fc->by0 >= fb->by0 &&
        fc->by1 <= fb->by1))
    return 0;
  const ih_polyline *lb = &s->lines[b], *lc = &s->lines[c];
  return ih__ring_contains(lb->xy, lb->n, lc->xy[0], lc->xy[1]);
}

/* For the listed rings, mark_inner = 0: mark each one inside another (nested);
 * mark_inner = 1: mark each one that has another inside. Rings never cross, so one
 * vertex decides. */
static int sweep(const ih_contour_set *s, linfo *li, const size_t *idx, size_t n, int mark_inner) {
  if (n < 2) return 0;
  sweep_item *it = malloc(n * sizeof *it);
  if (!it) return -1;
  for (size_t k = 0; k < n; k++) it[k] = (sweep_item){li[idx[k]].bx0, idx[k]};
  qsort(it, n, sizeof *it, cmp_sweep);
  for (size_t p = 0; p < n; p++) {
    size_t b = it[p].line;
    for (size_t q = p + 1; q < n && it[q].x0 <= li[b].bx1; q++) {
      size_t c = it[q].line;
      if (inside_of(s, li, c, b)) {
        if (mark_inner) li[b].nested = 1;
        else li[c].nested = 1;
      } else if (inside_of(s, li, b, c)) {
        if (mark_inner) li[c].nested = 1;
        else li[b].nested = 1;
      }
    }
  }
  free(it);
  return 0;
}

/* ---- the slope line on the fitted curve ---- */

static void bz_eval(const double c[8], double t, double *x, double *y, double *dx, double *dy) {
  double s = 1 - t;
  *x = s * s * s * c[0] + 3 * s * s * t * c[2] + 3 * s * t * t * c[4] + t * t * t * c[6];
  *y = s * s * s * c[1] + 3 * s * s * t * c[3] + 3 * s * t * t * c[5] + t * t * t * c[7];
  *dx = 3 * (s * s * (c[2] - c[0]) + 2 * s * t * (c[4] - c[2]) + t * t * (c[6] - c[4]));
  *dy = 3 * (s * s * (c[3] - c[1]) + 2 * s * t * (c[5] - c[3]) + t * t * (c[7] - c[5]));
}

/* The point of the spline v[0..n) nearest to (x, y), and the tangent there. */
static void nearest_on_spline(const ih_carto_vertex *v, size_t n, double x, double y, double *px,
                              double *py, double *tx, double *ty) {
  double best = INFINITY;
  *px = v[0].x, *py = v[0].y, *tx = 1, *ty = 0;
  for (size_t k = 0; k + 1 < n;) {
    if ((v[k].flags & IH_CARTO_CURVE_START) && k + 3 < n) {
      double c[8];
      for (int q = 0; q < 4; q++) c[2 * q] = v[k + q].x - x, c[2 * q + 1] = v[k + q].y - y;
      double bt = 0, bd = INFINITY, qx, qy, dx, dy;
      for (int q = 0; q <= 32; q++) {
        bz_eval(c, q / 32.0, &qx, &qy, &dx, &dy);
        double d = qx * qx + qy * qy;
        if (d < bd) bd = d, bt = q / 32.0;
      }
      for (int it = 0; it < 6; it++) { /* Newton on (Q - p) . Q' = 0, Q'' by differences */
        double h = 1e-6, qx2, qy2, dx2, dy2;
        bz_eval(c, bt, &qx, &qy, &dx, &dy);
        bz_eval(c, fmin(bt + h, 1), &qx2, &qy2, &dx2, &dy2);
        double f = qx * dx + qy * dy;
        double f2 = qx2 * dx2 + qy2 * dy2, df = (f2 - f) / (fmin(bt + h, 1) - bt);
        if (!(fabs(df) > 0) || bt + h > 1) break;
        double nt = bt - f / df;
        bt = nt < 0 ? 0 : nt > 1 ? 1 : nt;
      }
      bz_eval(c, bt, &qx, &qy, &dx, &dy);
      double d = qx * qx + qy * qy;
      if (d < best) {
        best = d;
        *px = qx + x, *py = qy + y;
        if (dx == 0 && dy == 0) dx = c[6] - c[0], dy = c[7] - c[1];
        *tx = dx, *ty = dy;
      }
      k += 3;
    } else {
      double ax = v[k].x - x, ay = v[k].y - y, bx = v[k + 1].x - x, by = v[k + 1].y - y;
      double ex = bx - ax, ey = by - ay, ee = ex * ex + ey * ey;
      double t = ee > 0 ? -(ax * ex + ay * ey) / ee : 0;
      t = t < 0 ? 0 : t > 1 ? 1 : t;
      double qx = ax + t * ex, qy = ay + t * ey, d = qx * qx + qy * qy;
      if (d < best && ee > 0) {
        best = d;
        *px = qx + x, *py = qy + y, *tx = ex, *ty = ey;
      }
      k += 1;
    }
  }
}

/* ---- form lines ---- */

static int same_grid(const ih_raster *a, const ih_raster *b) {
  return a->nx == b->nx && a->ny == b->ny && a->x0 == b->x0 && a->y0 == b->y0 && a->dx == b->dx &&
         a->dy == b->dy;
}

/* A view set of the half-level candidates, and their indices in the input. */
static int half_levels(const ih_contour_set *cand, double base, double interval, ih_contour_set *half,
                       size_t **idx) {
  memset(half, 0, sizeof *half);
  half->interval = interval / 2;
  half->base = base + interval / 2;
  half->lines = malloc((cand->count ? cand->count : 1) * sizeof *half->lines);
  *idx = malloc((cand->count ? cand->count : 1) * sizeof **idx);
  if (!half->lines || !*idx) return -1;
  for (size_t i = 0; i < cand->count; i++) {
    double t = (cand->lines[i].level - base) / interval, f = t - floor(t);
    if (fabs(f - 0.5) > 1e-6) continue;
    (*idx)[half->count] = i;
    half->lines[half->count++] = cand->lines[i];
  }
  return 0;
}

/* The view of a and b together, sorted by level. */
static int merge_view(const ih_contour_set *a, const ih_contour_set *b, ih_contour_set *m) {
  memset(m, 0, sizeof *m);
  m->interval = a->interval / 2;
  m->base = a->base;
  size_t n = a->count + b->count;
  m->lines = malloc((n ? n : 1) * sizeof *m->lines);
  if (!m->lines) return -1;
  size_t i = 0, j = 0;
  while (i < a->count || j < b->count) {
    if (j == b->count || (i < a->count && a->lines[i].level <= b->lines[j].level))
      m->lines[m->count++] = a->lines[i++];
    else
      m->lines[m->count++] = b->lines[j++];
  }
  return 0;
}

static ih_status form_pieces(const ih_contour_set *contours, const ih_raster *dem,
                             const ih_carto_formline_input *fi, const ih_carto_options *o,
                             ih_contour_set *pieces, size_t **src, ih_error *err) {
  ih_status st = IH_OK;
  ih_contour_set half = {0}, with = {0};
  size_t *hidx = NULL, *psrc = NULL;
  ih_raster ew = {0}, ewo = {0}, mask = {0};
  const ih_raster *pw = fi->err_with, *pwo = fi->err_without;
  if (!fi->candidates) return ih_fail(err, IH_ERR_ARG, "form lines: no candidate lines");
  if (!(contours->interval > 0))
    return ih_fail(err, IH_ERR_ARG, "form lines: the contour set has no interval");
  if (half_levels(fi->candidates, contours->base, contours->interval, &half, &hidx)) {
    st = ih_fail(err, IH_ERR_NOMEM, "form lines: out of memory");
    goto done;
  }
  if (fi->error_fn) {
    if (merge_view(contours, &half, &with)) {
      st = ih_fail(err, IH_ERR_NOMEM, "form lines: out of memory");
      goto done;
    }
    if ((st = fi->error_fn(fi->user, &with, dem, &ew, err))) {
      ih_error_prefix(err, "form lines, error with them: ");
      goto done;
    }
    if ((st = fi->error_fn(fi->user, contours, dem, &ewo, err))) {
      ih_error_prefix(err, "form lines, error without them: ");
      goto done;
    }
    pw = &ew;
    pwo = &ewo;
  }
  if (!pw || !pwo || !pw->z || !pwo->z) {
    st = ih_fail(err, IH_ERR_ARG, "form lines: no error rasters (neither error_fn nor err_with and err_without)");
    goto done;
  }
  if (!same_grid(pw, dem) || !same_grid(pwo, dem)) {
    st = ih_fail(err, IH_ERR_ARG, "form lines: the error rasters (%zux%zu, %zux%zu) are not on the "
                                  "DEM's grid (%zux%zu)",
                 pw->nx, pw->ny, pwo->nx, pwo->ny, dem->nx, dem->ny);
    goto done;
  }
  if ((st = ih_carto_formline_mask(pw, pwo, o->form_threshold, o->form_open_radius,
                                   o->form_close_radius, &mask, err)))
    goto done;
  if ((st = ih_carto_clip_lines(&half, &mask, o->form_min_length, pieces, &psrc, err))) goto done;
  for (size_t k = 0; k < pieces->count; k++) psrc[k] = hidx[psrc[k]];
  *src = psrc;
  psrc = NULL;
done:
  free(half.lines);
  free(with.lines);
  free(hidx);
  free(psrc);
  ih_raster_free(&ew);
  ih_raster_free(&ewo);
  ih_raster_free(&mask);
  return st;
}

/* ---- the driver ---- */

static ih_status check_options(const ih_carto_options *o, ih_error *err) {
  if (!(o->knoll_min_area >= 0) || !(o->knoll_max_area >= o->knoll_min_area))
    return ih_fail(err, IH_ERR_ARG, "carto: bad knoll areas %g, %g (need 0 <= min <= max)",
                   o->knoll_min_area, o->knoll_max_area);
  if (!(o->elongated_aspect >= 1))
    return ih_fail(err, IH_ERR_ARG, "carto: the elongated-knoll aspect must be >= 1, got %g",
                   o->elongated_aspect);
  if (o->index_every < 0)
    return ih_fail(err, IH_ERR_ARG, "carto: index_every must be >= 0, got %d", o->index_every);
  if (o->slope_lines < IH_SLOPE_NONE || o->slope_lines > IH_SLOPE_ALL)
    return ih_fail(err, IH_ERR_ARG, "carto: unknown slope-line rule %d", (int)o->slope_lines);
  if (!isfinite(o->bezier_error))
    return ih_fail(err, IH_ERR_ARG, "carto: the Bezier error must be finite");
  if (!(o->corner_angle > 0) || !isfinite(o->corner_angle))
    return ih_fail(err, IH_ERR_ARG, "carto: the corner angle must be > 0, got %g", o->corner_angle);
  if (!isfinite(o->form_threshold) || !(o->form_open_radius >= 0) || !(o->form_close_radius >= 0) ||
      !(o->form_min_length >= 0) || !isfinite(o->form_open_radius) || !isfinite(o->form_close_radius))
    return ih_fail(err, IH_ERR_ARG, "carto: bad form-line options");
  return IH_OK;
}

static int is_index(const ih_contour_set *s, double level, int every) {
  if (every <= 0 || !(s->interval > 0)) return 0;
  double k = (level - s->base) / s->interval, kr = floor(k + 0.5);
  if (fabs(k - kr) > 1e-6) return 0;
  return fmod(kr, (double)every) == 0;
}

ih_status ih_carto_build(const ih_contour_set *contours, const ih_raster *dem,
                         const ih_carto_formline_input *forms, const ih_carto_options *opt,
                         ih_carto_set *out, ih_carto_stats *stats, ih_error *err) {
  if (!contours || !dem || !out || !dem->z || (contours->count && !contours->lines))
    return ih_fail(err, IH_ERR_ARG, "carto: NULL argument");
  memset(out, 0, sizeof *out);
  ih_carto_options dflt;
  if (!opt) {
    ih_carto_options_default(&dflt);
    opt = &dflt;
  }
  ih_status st = check_options(opt, err);
  if (st) return st;
  ih_carto_stats S = {0};
  size_t nl = contours->count;
  linfo *li = calloc(nl ? nl : 1, sizeof *li);
  size_t *idx = calloc(nl ? nl : 1, sizeof *idx);
  fit_job *jobs = NULL;
  ih_bz_ws *ws = NULL;
  ih_contour_set pieces = {0};
  size_t *psrc = NULL, njobs = 0;
  int threads = ih_threads_resolve(opt->threads);
  if (!li || !idx) goto nomem;

  /* 1. classify */
  for (size_t i = 0; i < nl; i++) {
    const ih_polyline *l = &contours->lines[i];
    linfo *f = &li[i];
    f->role = R_LINE;
    if (!l->closed || l->n < 4) continue;
    f->a2 = ih__ring_area2(l->xy, l->n);
    f->area = 0.5 * fabs(f->a2);
    bbox(l, f);
    int winding = f->a2 < 0 ? 1 : -1; /* clockwise: higher inside */
    int dem_v = 0;
    if (f->area < opt->knoll_min_area) {
      f->role = R_DROP;
      S.loops_dropped++;
      continue;
    }
    if (f->area <= opt->knoll_max_area) {
      f->role = R_DOT;
      double cx, cy;
      ih__ring_centroid(l->xy, l->n, &cx, &cy);
      ih__ring_inside_point(l->xy, l->n, cx, cy, &f->px, &f->py);
      interior a = {.dem = dem, .level = l->level};
      if (ih__ring_pixels(dem, l->xy, l->n, acc_pixel, &a)) goto nomem;
      double zc = ih__dem_sample(dem, f->px, f->py);
      if (!isnan(zc)) a.sum += zc - l->level, a.cnt++;
      dem_v = a.cnt ? (a.sum > 0) - (a.sum < 0) : 0;
      if (!dem_v) dem_v = offset_verdict(dem, l, f->a2);
    } else {
      dem_v = offset_verdict(dem, l, f->a2);
    }
    if (dem_v && dem_v != winding) S.winding_disagreements++;
    f->verdict = dem_v ? dem_v : winding;
  }

  /* 2. dots: kinds, nesting */
  size_t nd = 0;
  for (size_t i = 0; i < nl; i++)
    if (li[i].role == R_DOT) idx[nd++] = i;
  if (sweep(contours, li, idx, nd, 0)) goto nomem;
  for (size_t q = 0; q < nd; q++) {
    linfo *f = &li[idx[q]];
    const ih_polyline *l = &contours->lines[idx[q]];
    if (f->nested) {
      S.nested_dots_dropped++;
      continue;
    }
    if (f->verdict < 0) {
      f->kind = IH_CARTO_DEPRESSION;
      S.depressions++;
      continue;
    }
    ih_carto_rect r;
    if ((st = ih_carto_min_rect(l->xy, l->n - 1, &r, err))) goto fail;
    if (r.width == 0 || r.length / r.width > opt->elongated_aspect) {
      f->kind = IH_CARTO_ELONGATED_KNOLL;
      f->angle = r.angle;
      S.elongated_knolls++;
    } else {
      f->kind = IH_CARTO_KNOLL;
      S.knolls++;
    }
  }

  /* 3. slope lines */
  if (opt->slope_lines != IH_SLOPE_NONE) {
    size_t ndep = 0;
    for (size_t i = 0; i < nl; i++)
      if (li[i].role == R_LINE && li[i].verdict < 0 && contours->lines[i].closed &&
          contours->lines[i].n >= 4)
        idx[ndep++] = i;
    if (opt->slope_lines == IH_SLOPE_INNERMOST && sweep(contours, li, idx, ndep, 1)) goto nomem;
    for (size_t q = 0; q < ndep; q++) {
      linfo *f = &li[idx[q]];
      const ih_polyline *l = &contours->lines[idx[q]];
      if (opt->slope_lines == IH_SLOPE_INNERMOST && f->nested) continue;
      f->tick = 1;
      interior a = {.dem = dem, .level = l->level};
      if (ih__ring_pixels(dem, l->xy, l->n, acc_pixel, &a)) goto nomem;
      double gx, gy;
      if (a.cnt) {
        gx = dem->x0 + (a.imin + 0.5) * dem->dx;
        gy = dem->y0 - (a.jmin + 0.5) * dem->dy;
      } else {
        ih__ring_centroid(l->xy, l->n, &gx, &gy);
      }
      double bd = INFINITY;
      for (size_t k = 0; k + 1 < l->n; k++) {
        double d = hypot(l->xy[2 * k] - gx, l->xy[2 * k + 1] - gy);
        if (d < bd) bd = d, f->tx = l->xy[2 * k], f->ty = l->xy[2 * k + 1];
      }
    }
  }

  /* form-line pieces */
  if (forms && (st = form_pieces(contours, dem, forms, opt, &pieces, &psrc, err))) goto fail;

  /* 4. fit */
  size_t nlines = 0;
  for (size_t i = 0; i < nl; i++) nlines += li[i].role == R_LINE;
  jobs = calloc(nlines + pieces.count + 1, sizeof *jobs);
  ws = calloc((size_t)threads, sizeof *ws);
  if (!jobs || !ws) goto nomem;
  for (size_t i = 0; i < nl; i++) {
    if (li[i].role != R_LINE) continue;
    const ih_polyline *l = &contours->lines[i];
    li[i].job = njobs;
    jobs[njobs++] = (fit_job){l->xy, l->n, l->closed && l->n >= 4, {0}, {0}};
  }
  for (size_t k = 0; k < pieces.count; k++) {
    const ih_polyline *l = &pieces.lines[k];
    jobs[njobs++] = (fit_job){l->xy, l->n, l->closed && l->n >= 4, {0}, {0}};
  }
  fit_ctx fc = {jobs, ws, opt->bezier_error, opt->corner_angle};
  if (ih_parallel_for(njobs, threads, fit_one, &fc)) goto nomem;

  /* 5 and 6: count, then write */
  size_t nf = 0, nv = 0;
  for (size_t i = 0; i < nl; i++) {
    if (li[i].role == R_DOT && !li[i].nested) nf++, nv++;
    if (li[i].role == R_LINE) nf += 1 + li[i].tick, nv += jobs[li[i].job].out.n + li[i].tick;
  }
  for (size_t k = nlines; k < njobs; k++) nf++, nv += jobs[k].out.n;
  out->features = malloc((nf ? nf : 1) * sizeof *out->features);
  out->pool_ = malloc((nv ? nv : 1) * sizeof *out->pool_);
  if (!out->features || !out->pool_) goto nomem;
  ih_carto_vertex *pv = out->pool_;
  for (size_t i = 0; i < nl; i++) {
    const ih_polyline *l = &contours->lines[i];
    linfo *f = &li[i];
    if (f->role == R_DOT && !f->nested) {
      *pv = (ih_carto_vertex){f->px, f->py, 0};
      out->features[out->count++] = (ih_carto_feature){f->kind, ih_carto_code(f->kind), IH_CARTO_POINT,
                                                        1, pv, f->angle, l->level, i};
      pv++;
    }
    if (f->role != R_LINE) continue;
    fit_job *j = &jobs[f->job];
    ih_carto_kind kind = is_index(contours, l->level, opt->index_every) ? IH_CARTO_INDEX_CONTOUR
                                                                         : IH_CARTO_CONTOUR;
    if (kind == IH_CARTO_INDEX_CONTOUR) S.index_contours++;
    else S.contours++;
    memcpy(pv, j->out.v, j->out.n * sizeof *pv);
    out->features[out->count++] = (ih_carto_feature){
        kind, ih_carto_code(kind), j->closed ? IH_CARTO_RING : IH_CARTO_LINE, j->out.n, pv, 0, l->level, i};
    pv += j->out.n;
    if (f->tick) {
      double px, py, tx, ty;
      nearest_on_spline(j->out.v, j->out.n, f->tx, f->ty, &px, &py, &tx, &ty);
      double nx = -ty, ny = tx; /* left of the direction of travel */
      if (f->a2 < 0) nx = -nx, ny = -ny;
      *pv = (ih_carto_vertex){px, py, 0};
      out->features[out->count++] = (ih_carto_feature){IH_CARTO_SLOPE_LINE,
                                                        ih_carto_code(IH_CARTO_SLOPE_LINE),
                                                        IH_CARTO_POINT,
                                                        1,
                                                        pv,
                                                        atan2(ny, nx),
                                                        l->level,
                                                        i};
      pv++;
      S.slope_lines++;
    }
  }
  for (size_t k = nlines; k < njobs; k++) {
    fit_job *j = &jobs[k];
    size_t p = k - nlines;
    memcpy(pv, j->out.v, j->out.n * sizeof *pv);
    out->features[out->count++] = (ih_carto_feature){IH_CARTO_FORM_LINE,
                                                      ih_carto_code(IH_CARTO_FORM_LINE),
                                                      j->closed ? IH_CARTO_RING : IH_CARTO_LINE,
                                                      j->out.n,
                                                      pv,
                                                      0,
                                                      pieces.lines[p].level,
                                                      psrc[p]};
    pv += j->out.n;
    S.form_lines++;
  }
  for (size_t k = 0; k < njobs; k++) {
    S.vertices_in += jobs[k].n;
    S.vertices_out += jobs[k].out.n;
    S.curves += jobs[k].st.curves;
    S.straights += jobs[k].st.straights;
    S.corners += jobs[k].st.corners;
  }
  if (stats) *stats = S;
  goto cleanup;

nomem:
  st = ih_fail(err, IH_ERR_NOMEM, "carto: out of memory (%zu lines)", nl);
fail:
  ih_carto_set_free(out);
cleanup:
  if (jobs)
    for (size_t k = 0; k < njobs; k++) free(jobs[k].out.v);
  if (ws)
    for (int t = 0; t < threads; t++) ih__bz_ws_free(&ws[t]);
  free(jobs);
  free(ws);
  free(li);
  free(idx);
  free(psrc);
  ih_contour_set_free(&pieces);
  return st;
}
