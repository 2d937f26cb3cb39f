/* src/score/sites.c: the interpolation sites of the re-interpolation I (thesis §3.3):
 * contour vertices with their levels and gradients, and four ghost points, triangulated
 * (tin.h) on an integer frame of 1/500 pixel.
 *
 * Gradient of a contour vertex (thesis eq. 3.3): the direction ĝ is the unit normal to
 * the RIGHT of the line's tangent, the tangent being the sum of the unit directions of
 * the segments before and after the vertex (the bisector; one segment at an open end;
 * zero-length segments are skipped over). The magnitude is
 *     l_i = max over Delaunay neighbours k of (z_k − z_i) (u_ki · ĝ) / |u_ki|²,
 *     |∇_i| = max(l_i, s),
 * u_ki = p_k − p_i (the ghosts count as neighbours). When l_i <= 0 (no neighbour rises
 * along ĝ) but the largest slope along −ĝ, r_i = max (z_k − z_i) (u_ki · −ĝ) / |u_ki|², is
 * > 0, the neighbours say the line's higher side is its left: the direction is turned
 * round, ∇_i = −ĝ max(r_i, s). So the line's direction decides only where its
 * neighbours cannot (both sides rise, or none does): a line read backwards gets the same
 * gradients wherever they can (issue 16: `isohyp score` orients a file's lines by T, and
 * on flat ground one line of a set turned the other way by T changed the whole area's
 * mse from 0.098 to 0.398 through min_slope pointing downhill). A vertex with no defined tangent
 * (all its neighbours on the line coincide with it) gets gradient 0.
 *
 * Ghost points: at the centres of the four corner pixels of T, value T there (the
 * nearest valid sample of T when the corner is missing), gradient 0. They are given to
 * the triangulation first, so that a contour vertex within half a unit of a corner merges
 * into the ghost (IH_TIN_DUP_FIRST). Contour vertices outside the frame (possible only
 * for lines that were not clipped, or by rounding) are dropped, and the points where
 * the line's segments cross the frame are added instead, with the segment's direction.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "score/score_internal.h"

void ih__sc_sites_free(sc_sites *S) {
  if (!S) return;
  ih_tin_free(S->tin);
  free(S->x);
  free(S->y);
  free(S->z);
  free(S->gx);
  free(S->gy);
  free(S->tv);
  free(S->adj);
  free(S->cx);
  free(S->cy);
  free(S->r2);
  free(S->site_bits);
  free(S->site_cells);
  for (int i = 0; i < 4; i++) free(S->side[i]);
  memset(S, 0, sizeof *S);
}

ih_status ih__sc_check(const ih_raster *T, const ih_score_options *o, double *min_slope,
                       ih_error *err) {
  if (!T || !T->z || T->nx < 2 || T->ny < 2)
    return ih_fail(err, IH_ERR_ARG, "score: the DEM must be at least 2 x 2 pixels");
  if (!(T->dx > 0) || fabs(T->dx - T->dy) > 1e-9 * T->dx)
    return ih_fail(err, IH_ERR_ARG,
                   "score: the DEM's pixels must be square (%.17g x %.17g map units)", T->dx,
                   T->dy);
  double span = (double)(T->nx > T->ny ? T->nx : T->ny) * IH_SC_UNITS;
  if (span >= (double)IH_TIN_MAX_SPAN)
    return ih_fail(err, IH_ERR_ARG, "score: the DEM is too large (%zu x %zu pixels, at most %lld)",
                   T->nx, T->ny, (long long)(IH_TIN_MAX_SPAN / IH_SC_UNITS) - 1);
  if (o) {
    if (!(o->interval > 0) || !isfinite(o->interval))
      return ih_fail(err, IH_ERR_ARG, "score: the interval must be positive");
    if (!(o->lambda >= 0) || !isfinite(o->lambda))
      return ih_fail(err, IH_ERR_ARG, "score: lambda must be >= 0");
    if (!(o->simplify >= 0) || !isfinite(o->simplify))
      return ih_fail(err, IH_ERR_ARG, "score: the simplification tolerance must be >= 0");
    if (!isnan(o->min_slope) && !(o->min_slope >= 0 && isfinite(o->min_slope)))
      return ih_fail(err, IH_ERR_ARG, "score: min_slope must be >= 0");
    if (!isfinite(o->base)) return ih_fail(err, IH_ERR_ARG, "score: the base must be finite");
    if (!(o->knoll_area >= 0) || !isfinite(o->knoll_area))
      return ih_fail(err, IH_ERR_ARG, "score: the dots' area (knoll_area) must be >= 0");
  }
  if (min_slope) {
    ih_score_options d;
    ih_score_options_default(&d);
    *min_slope = ih_score_min_slope(o ? o : &d);
  }
  return IH_OK;
}

/* T's value at pixel (i, j), or the nearest valid sample's. NAN if T has none. */
static double corner_value(const ih_raster *T, size_t i, size_t j) {
  float v = T->z[j * T->nx + i];
  if (!ih_raster_missing(T, v)) return v;
  double best = INFINITY, bv = NAN;
  for (size_t jj = 0; jj < T->ny; jj++)
    for (size_t ii = 0; ii < T->nx; ii++) {
      float w = T->z[jj * T->nx + ii];
      if (ih_raster_missing(T, w)) continue;
      double di = (double)ii - (double)i, dj = (double)jj - (double)j, d = di * di + dj * dj;
      if (d < best) best = d, bv = w;
    }
  return bv;
}

typedef struct {
  size_t n, cap;
  double *x, *y, *z, *ux, *uy; /* frame doubles, value, unit gradient direction */
} pts;

static int pts_push(pts *P, double x, double y, double z, double ux, double uy) {
  if (P->n == P->cap) {
    size_t cap = P->cap ? 2 * P->cap : 1024;
    double *a[5] = {P->x, P->y, P->z, P->ux, P->uy};
    for (int i = 0; i < 5; i++) {
      double *na = realloc(a[i], cap * sizeof *na);
      if (!na) return -1;
      a[i] = na;
    }
    P->x = a[0], P->y = a[1], P->z = a[2], P->ux = a[3], P->uy = a[4];
    P->cap = cap;
  }
  P->x[P->n] = x, P->y[P->n] = y, P->z[P->n] = z, P->ux[P->n] = ux, P->uy[P->n] = uy;
  P->n++;
  return 0;
}

static void pts_free(pts *P) {
  free(P->x), free(P->y), free(P->z), free(P->ux), free(P->uy);
}

/* Unit normal to the right of (tx, ty), or 0. */
static void right_normal(double tx, double ty, double *ux, double *uy) {
  double l = hypot(tx, ty);
  if (!(l > 0)) {
    *ux = *uy = 0;
    return;
  }
  *ux = ty / l;
  *uy = -tx / l;
}

/* The vertices of one line (frame coordinates fx, fy, m distinct-or-not vertices, cyclic
 * when closed) as sites. */
static int line_sites(pts *P, const double *fx, const double *fy, size_t m, int closed, double z,
                      double W, double H) {
  const double tol = 1e-6;
  for (size_t k = 0; k < m; k++) {
    double px = fx[k], py = fy[k];
    /* the previous and next vertices that differ from this one */
    double tx = 0, ty = 0;
    for (size_t s = 1; s < m; s++) {
      if (!closed && s > k) break;
      size_t a = (k + m - s) % m;
      double ex = px - fx[a], ey = py - fy[a], l = hypot(ex, ey);
      if (l > 0) {
        tx += ex / l, ty += ey / l;
        break;
      }
    }
    for (size_t s = 1; s < m; s++) {
      if (!closed && k + s >= m) break;
      size_t b = (k + s) % m;
      double ex = fx[b] - px, ey = fy[b] - py, l = hypot(ex, ey);
      if (l > 0) {
        tx += ex / l, ty += ey / l;
        break;
      }
    }
    double ux, uy;
    right_normal(tx, ty, &ux, &uy);
    if (px >= -tol && px <= W + tol && py >= -tol && py <= H + tol) {
      if (pts_push(P, px, py, z, ux, uy)) return -1;
    }
    /* where the segment to the next vertex crosses the frame (Liang-Barsky) */
    if (!closed && k + 1 >= m) continue;
    size_t kn = (k + 1) % m;
    double dx = fx[kn] - px, dy = fy[kn] - py;
    int in_a = px >= -tol && px <= W + tol && py >= -tol && py <= H + tol;
    int in_b = fx[kn] >= -tol && fx[kn] <= W + tol && fy[kn] >= -tol && fy[kn] <= H + tol;
    if (in_a && in_b) continue;
    double t0, t1;
    int ok = ih_clip_segment(px, py, dx, dy, 0, W, 0, H, &t0, &t1);
    if (!ok) continue;
    right_normal(dx, dy, &ux, &uy);
    if (!in_a && t0 > 0 && t0 < 1 && pts_push(P, px + t0 * dx, py + t0 * dy, z, ux, uy)) return -1;
    if (!in_b && t1 < 1 && t1 > 0 && t1 > t0 && pts_push(P, px + t1 * dx, py + t1 * dy, z, ux, uy))
      return -1;
  }
  return 0;
}

/* Shell sort of site indices by key (qsort has no context argument in C11). */
static void sort_by_key(int32_t *v, size_t n, const int32_t *key) {
  size_t gap = 1;
  while (gap < n / 3) gap = 3 * gap + 1;
  for (; gap > 0; gap /= 3)
    for (size_t i = gap; i < n; i++) {
      int32_t t = v[i];
      size_t j = i;
      while (j >= gap && key[v[j - gap]] > key[t]) {
        v[j] = v[j - gap];
        j -= gap;
      }
      v[j] = t;
    }
}

ih_status ih__sc_sites_init(sc_sites *S, size_t nx, size_t ny, double unit, size_t n,
                            const int32_t *ix, const int32_t *iy, const double *z, const double *gx,
                            const double *gy, ih_error *err) {
  memset(S, 0, sizeof *S);
  S->nx = nx, S->ny = ny;
  S->unit = unit;
  S->W = (int32_t)((nx - 1) * IH_SC_UNITS);
  S->H = (int32_t)((ny - 1) * IH_SC_UNITS);
  ih_tin_options to = {IH_TIN_DUP_FIRST};
  ih_status st = ih_tin_build(n, ix, iy, z, &to, &S->tin, err);
  if (st) {
    ih_error_prefix(err, "score: triangulating the contour vertices: ");
    ih__sc_sites_free(S);
    return st;
  }
  size_t ns = ih_tin_site_count(S->tin);
  S->n = ns;
  S->x = malloc(ns * sizeof *S->x);
  S->y = malloc(ns * sizeof *S->y);
  S->z = malloc(ns * sizeof *S->z);
  S->gx = malloc(ns * sizeof *S->gx);
  S->gy = malloc(ns * sizeof *S->gy);
  S->site_bits = calloc(nx * ny / 8 + 1, 1);
  S->site_cells = malloc((ns ? ns : 1) * sizeof *S->site_cells);
  size_t nt = ih_tin_triangle_count(S->tin);
  S->ntri = nt;
  S->tv = malloc(3 * nt * sizeof *S->tv);
  S->adj = malloc(3 * nt * sizeof *S->adj);
  int32_t *nbt = malloc(3 * nt * sizeof *nbt);
  S->cx = malloc(nt * sizeof *S->cx);
  S->cy = malloc(nt * sizeof *S->cy);
  S->r2 = malloc(nt * sizeof *S->r2);
  for (int sd = 0; sd < 4; sd++) S->side[sd] = malloc((ns ? ns : 1) * sizeof *S->side[sd]);
  if (!S->x || !S->y || !S->z || !S->gx || !S->gy || !S->site_bits || !S->site_cells || !S->tv || !S->adj || !nbt ||
      !S->cx || !S->cy || !S->r2 || !S->side[0] || !S->side[1] || !S->side[2] || !S->side[3]) {
    free(nbt);
    ih__sc_sites_free(S);
    return ih_fail(err, IH_ERR_NOMEM, "score: out of memory building the interpolation sites");
  }
  for (size_t s = 0; s < ns; s++) {
    ih_tin_site(S->tin, s, &S->x[s], &S->y[s], &S->z[s]);
    size_t in = ih_tin_site_input(S->tin, s);
    S->gx[s] = gx[in];
    S->gy[s] = gy[in];
    if (S->x[s] % IH_SC_UNITS == 0 && S->y[s] % IH_SC_UNITS == 0 && S->x[s] >= 0 &&
        S->y[s] >= 0 && S->x[s] <= S->W && S->y[s] <= S->H) {
      size_t i = (size_t)(S->x[s] / IH_SC_UNITS), j = ny - 1 - (size_t)(S->y[s] / IH_SC_UNITS);
      size_t c = j * nx + i;
      S->site_bits[c >> 3] |= (uint8_t)(1u << (c & 7));
      S->site_cells[S->nsite_cells++] = (int64_t)c << 32 | (int64_t)s;
    }
  }
  /* sort the pairs by cell (insertion sort: few, and mostly in order) */
  for (size_t a = 1; a < S->nsite_cells; a++) {
    int64_t t = S->site_cells[a];
    size_t b = a;
    while (b > 0 && S->site_cells[b - 1] > t) S->site_cells[b] = S->site_cells[b - 1], b--;
    S->site_cells[b] = t;
  }
  /* triangles, adjacency, circumcircles */
  for (size_t t = 0; t < nt; t++) ih_tin_triangle(S->tin, t, S->tv + 3 * t, nbt + 3 * t);
  for (size_t t = 0; t < nt; t++) {
    const int32_t *v = S->tv + 3 * t;
    for (int k = 0; k < 3; k++) {
      int32_t u = nbt[3 * t + k], a = v[k], b = v[(k + 1) % 3];
      S->adj[3 * t + k] = -1;
      if (u < 0) continue;
      for (int m = 0; m < 3; m++)
        if (S->tv[3 * u + m] == b && S->tv[3 * u + (m + 1) % 3] == a) S->adj[3 * t + k] = 3 * u + m;
    }
    double ax = S->x[v[0]], ay = S->y[v[0]];
    double bx = S->x[v[1]] - ax, by = S->y[v[1]] - ay;
    double cx = S->x[v[2]] - ax, cy = S->y[v[2]] - ay;
    double bl = bx * bx + by * by, cl = cx * cx + cy * cy;
    double inv = 0.5 / (bx * cy - by * cx);
    double ox = (cy * bl - by * cl) * inv, oy = (bx * cl - cx * bl) * inv;
    S->cx[t] = ax + ox;
    S->cy[t] = ay + oy;
    S->r2[t] = ox * ox + oy * oy;
  }
  free(nbt);
  /* sites on the frame's sides */
  for (size_t s = 0; s < ns; s++) {
    if (S->y[s] == 0) S->side[0][S->nside[0]++] = (int32_t)s;
    if (S->y[s] == S->H) S->side[1][S->nside[1]++] = (int32_t)s;
    if (S->x[s] == 0) S->side[2][S->nside[2]++] = (int32_t)s;
    if (S->x[s] == S->W) S->side[3][S->nside[3]++] = (int32_t)s;
  }
  sort_by_key(S->side[0], S->nside[0], S->x);
  sort_by_key(S->side[1], S->nside[1], S->x);
  sort_by_key(S->side[2], S->nside[2], S->y);
  sort_by_key(S->side[3], S->nside[3], S->y);
  return IH_OK;
}

ih_status ih__sc_sites_build(const ih_raster *T, const ih_contour_set *C, double min_slope,
                             sc_sites *S, ih_error *err) {
  memset(S, 0, sizeof *S);
  ih_status st = ih__sc_check(T, NULL, NULL, err);
  if (st) return st;
  size_t nx = T->nx, ny = T->ny;
  double unit = T->dx / IH_SC_UNITS;
  double W = (double)((nx - 1) * IH_SC_UNITS), H = (double)((ny - 1) * IH_SC_UNITS);
  double fx0 = T->x0 + 0.5 * T->dx, fy0 = T->y0 - ((double)ny - 0.5) * T->dy;

  pts P = {0};
  double *fx = NULL, *fy = NULL;
  int32_t *ix = NULL, *iy = NULL, *nbuf = NULL;
  double *mag = NULL;
  /* ghosts first */
  size_t ci[4] = {0, nx - 1, 0, nx - 1}, cj[4] = {ny - 1, ny - 1, 0, 0};
  for (int c = 0; c < 4; c++) {
    double v = corner_value(T, ci[c], cj[c]);
    if (isnan(v)) {
      pts_free(&P);
      return ih_fail(err, IH_ERR_EMPTY, "score: the DEM has no valid sample");
    }
    if (pts_push(&P, (double)ci[c] * IH_SC_UNITS, (double)(ny - 1 - cj[c]) * IH_SC_UNITS, v, 0, 0))
      goto nomem;
  }
  size_t cap = 0;
  for (size_t l = 0; C && l < C->count; l++) {
    const ih_polyline *L = &C->lines[l];
    if (!isfinite(L->level)) {
      free(fx), free(fy), pts_free(&P);
      return ih_fail(err, IH_ERR_ARG, "score: line %zu has a non-finite level", l);
    }
    size_t m = L->closed && L->n > 1 ? L->n - 1 : L->n;
    if (m > cap) {
      cap = m;
      free(fx), free(fy);
      fx = malloc(cap * sizeof *fx);
      fy = malloc(cap * sizeof *fy);
      if (!fx || !fy) goto nomem;
    }
    for (size_t k = 0; k < m; k++) {
      fx[k] = (L->xy[2 * k] - fx0) / unit;
      fy[k] = (L->xy[2 * k + 1] - fy0) / unit;
      if (!isfinite(fx[k]) || !isfinite(fy[k])) {
        free(fx), free(fy), pts_free(&P);
        return ih_fail(err, IH_ERR_ARG, "score: line %zu has a non-finite vertex", l);
      }
    }
    if (line_sites(&P, fx, fy, m, L->closed && L->n > 1, L->level, W, H)) goto nomem;
  }
  free(fx), free(fy);
  fx = fy = NULL;

  size_t n = P.n;
  ix = malloc(n * sizeof *ix);
  iy = malloc(n * sizeof *iy);
  if (!ix || !iy) goto nomem;
  for (size_t i = 0; i < n; i++) {
    double x = nearbyint(P.x[i]), y = nearbyint(P.y[i]);
    ix[i] = (int32_t)(x < 0 ? 0 : x > W ? W : x);
    iy[i] = (int32_t)(y < 0 ? 0 : y > H ? H : y);
  }
  st = ih__sc_sites_init(S, nx, ny, unit, n, ix, iy, P.z, P.ux, P.uy, err);
  free(ix), free(iy);
  ix = iy = NULL;
  pts_free(&P);
  if (st) return st;

  /* magnitudes (eq. 3.3): the neighbours' slopes along the direction, clamped below */
  size_t ns = S->n, nbcap = 64;
  double s_units = min_slope * unit; /* z per integer unit */
  nbuf = malloc(nbcap * sizeof *nbuf);
  mag = malloc((ns ? ns : 1) * sizeof *mag);
  if (!nbuf || !mag) goto nomem_s;
  for (size_t s = 0; s < ns; s++) {
    double ux = S->gx[s], uy = S->gy[s];
    if (ux == 0 && uy == 0) {
      mag[s] = 0;
      continue;
    }
    size_t k = ih_tin_site_neighbors(S->tin, s, nbuf, nbcap);
    if (k > nbcap) {
      while (nbcap < k) nbcap *= 2;
      int32_t *nb2 = realloc(nbuf, nbcap * sizeof *nb2);
      if (!nb2) goto nomem_s;
      nbuf = nb2;
      k = ih_tin_site_neighbors(S->tin, s, nbuf, nbcap);
    }
    double l = -INFINITY, r = -INFINITY; /* the largest slope along ĝ, along −ĝ */
    for (size_t i = 0; i < k; i++) {
      int32_t o = nbuf[i];
      double ex = (double)S->x[o] - S->x[s], ey = (double)S->y[o] - S->y[s];
      double v = (S->z[o] - S->z[s]) * (ex * ux + ey * uy) / (ex * ex + ey * ey);
      if (v > l) l = v;
      if (-v > r) r = -v;
    }
    if (l <= 0 && r > 0) mag[s] = -(r > s_units ? r : s_units); /* turned round */
    else mag[s] = l > s_units ? l : s_units;
  }
  for (size_t s = 0; s < ns; s++) S->gx[s] *= mag[s], S->gy[s] *= mag[s];
  free(mag), free(nbuf);
  return IH_OK;
nomem_s:
  free(mag), free(nbuf);
  ih__sc_sites_free(S);
  return ih_fail(err, IH_ERR_NOMEM, "score: out of memory building the interpolation sites");
nomem:
  free(fx), free(fy), free(ix), free(iy);
  pts_free(&P);
  return ih_fail(err, IH_ERR_NOMEM, "score: out of memory building the interpolation sites");
}

double ih__sc_z1(const sc_sites *S, size_t k, const int32_t *site, const double *w, const double *d,
                 double qx, double qy) {
  double swd = 0, swid = 0, swd2 = 0, z0 = 0, zeta = 0;
  for (size_t i = 0; i < k; i++) {
    int32_t s = site[i];
    if (d[i] == 0) return S->z[s];
    double wi = w[i], di = d[i], wid = wi / di;
    swd += wi * di;
    swid += wid;
    swd2 += wi * di * di;
    z0 += wi * S->z[s];
    zeta += wid * (S->z[s] + S->gx[s] * (qx - S->x[s]) + S->gy[s] * (qy - S->y[s]));
  }
  double alpha = swd / swid, beta = swd2;
  zeta /= swid;
  return (alpha * z0 + beta * zeta) / (alpha + beta);
}
