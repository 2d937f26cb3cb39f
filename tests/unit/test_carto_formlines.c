/* tests/unit/test_carto_formlines.c: the form-line parts that do not need the contour
 * score stage, on synthetic error rasters:
 *   - the mask (ih_carto_formline_mask) equals a brute-force threshold + disk opening +
 *     disk closing (every pair of pixel centres compared, anisotropic pixels, NaNs, the
 *     raster's border neutral) on random rasters; a small blob is opened away, a large
 *     disk survives, a narrow gap is closed;
 *   - clipping (ih_carto_clip_lines) against closed forms: the kept piece of a line
 *     ends exactly on the mask's cell edges, pieces below the minimum length go, a ring
 *     wholly inside stays a ring, a ring cut by a half-plane is one piece (joined across
 *     its start) of length about pi R;
 *   - ih_carto_build with an error callback: it is called with the contours plus the
 *     half-level candidates and with the contours alone, and the 103 features lie in
 *     the region where the synthetic error worsens; the precomputed-raster route gives
 *     the same features; grid mismatches and callback failures are reported.
 */
#include <string.h>

#include "check.h"
#include "unit/carto_util.h"

/* ---- brute-force morphology ---- */

static void brute_morph(unsigned char *m, size_t nx, size_t ny, double dx, double dy, double r, int dilate) {
  if (!(r > 0)) return;
  unsigned char *o = malloc(nx * ny);
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      int any = 0, all = 1;
      for (size_t b = 0; b < ny; b++)
        for (size_t a = 0; a < nx; a++) {
          double ddx = ((double)a - (double)i) * dx, ddy = ((double)b - (double)j) * dy;
          if (ddx * ddx + ddy * ddy > r * r) continue;
          if (m[b * nx + a]) any = 1;
          else all = 0;
        }
      o[j * nx + i] = dilate ? any : (m[j * nx + i] && all);
    }
  memcpy(m, o, nx * ny);
  free(o);
}

static ih_raster zero_raster(size_t nx, size_t ny, double dx, double dy) {
  ih_raster r;
  if (ih_raster_alloc(&r, nx, ny, 500, 800, dx, dy, NULL, NULL)) exit(1);
  for (size_t q = 0; q < nx * ny; q++) r.z[q] = 0;
  return r;
}

static void test_mask_brute(void) {
  uint64_t seed = 5;
  const double radii[][2] = {{2.3, 3.1}, {0, 2}, {1.5, 0}, {4, 4}, {1, 1}};
  for (int trial = 0; trial < 10; trial++) {
    size_t nx = 30 + (size_t)(urand(&seed) * 20), ny = 25 + (size_t)(urand(&seed) * 15);
    double dx = 1, dy = trial % 2 ? 1.5 : 1;
    ih_raster ew = zero_raster(nx, ny, dx, dy), ewo = zero_raster(nx, ny, dx, dy);
    /* blobs of worsening plus speckle, some NaNs */
    for (int b = 0; b < 6; b++) {
      double cx = urand(&seed) * nx, cy = urand(&seed) * ny, rr = 1 + 6 * urand(&seed);
      for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++)
          if (hypot(i - cx, j - cy) < rr) ewo.z[j * nx + i] = 1.5f;
    }
    for (size_t q = 0; q < nx * ny; q++) {
      double u = urand(&seed);
      if (u < 0.05) ewo.z[q] = 2;
      else if (u < 0.07) ew.z[q] = NAN;
      else if (u < 0.1) ew.z[q] = 1.4f; /* cancels the worsening */
    }
    for (int k = 0; k < 5; k++) {
      double ro = radii[k][0], rc = radii[k][1];
      ih_raster mask;
      CHECK(ih_carto_formline_mask(&ew, &ewo, 0.5, ro, rc, &mask, NULL) == IH_OK);
      unsigned char *m = malloc(nx * ny);
      for (size_t q = 0; q < nx * ny; q++) m[q] = !isnan(ew.z[q]) && ewo.z[q] - ew.z[q] > 0.5;
      brute_morph(m, nx, ny, dx, dy, ro, 0);
      brute_morph(m, nx, ny, dx, dy, ro, 1);
      brute_morph(m, nx, ny, dx, dy, rc, 1);
      brute_morph(m, nx, ny, dx, dy, rc, 0);
      size_t diff = 0, on = 0;
      for (size_t q = 0; q < nx * ny; q++) diff += (mask.z[q] != 0) != m[q], on += m[q];
      CHECK_MSG(diff == 0, "trial %d radii %g %g: %zu pixels differ (%zu on)", trial, ro, rc, diff, on);
      CHECK(mask.nx == nx && mask.ny == ny && mask.x0 == ew.x0 && mask.dy == ew.dy);
      free(m);
      ih_raster_free(&mask);
    }
    ih_raster_free(&ew);
    ih_raster_free(&ewo);
  }
}

static void test_mask_shapes(void) {
  size_t nx = 80, ny = 60;
  ih_raster ew = zero_raster(nx, ny, 1, 1), ewo = zero_raster(nx, ny, 1, 1);
  /* a 3x3 blob, a disk of radius 12, two disks of radius 7 with a 3-pixel gap */
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      int in = (i >= 5 && i < 8 && j >= 5 && j < 8) || hypot(i - 20.0, j - 35.0) <= 12 ||
               hypot(i - 50.0, j - 20.0) <= 7 || hypot(i - 67.0, j - 20.0) <= 7;
      if (in) ewo.z[j * nx + i] = 1;
    }
  ih_raster mask;
  CHECK(ih_carto_formline_mask(&ew, &ewo, 0.5, 2, 3, &mask, NULL) == IH_OK);
  size_t blob = 0, disk = 0, disk_on = 0;
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      if (i >= 5 && i < 8 && j >= 5 && j < 8) blob += mask.z[j * nx + i] != 0;
      if (hypot(i - 20.0, j - 35.0) <= 12) disk++, disk_on += mask.z[j * nx + i] != 0;
    }
  CHECK(blob == 0);
  CHECK_MSG(disk_on == disk, "disk: %zu of %zu", disk_on, disk);
  CHECK(mask.z[20 * nx + 58] != 0 && mask.z[20 * nx + 59] != 0); /* the gap, closed */
  ih_raster_free(&mask);
  CHECK(ih_carto_formline_mask(&ew, &ewo, 0.5, 0, 0, &mask, NULL) == IH_OK);
  CHECK(mask.z[20 * nx + 58] == 0 && mask.z[6 * nx + 6] != 0); /* no morphology: as thresholded */
  ih_raster_free(&mask);
  ih_raster other = zero_raster(nx + 1, ny, 1, 1);
  ih_error err = {0};
  CHECK(ih_carto_formline_mask(&ew, &other, 0.5, 2, 3, &mask, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "different grids") != NULL);
  ih_raster_free(&other);
  ih_raster_free(&ew);
  ih_raster_free(&ewo);
}

/* ---- clipping ---- */

static ih_raster column_mask(size_t c0, size_t c1) { /* cells x in [c0, c1) of a 100 x 60 grid */
  ih_raster m;
  if (ih_raster_alloc(&m, 100, 60, 0, 60, 1, 1, NULL, NULL)) exit(1);
  for (size_t j = 0; j < 60; j++)
    for (size_t i = 0; i < 100; i++) m.z[j * 100 + i] = i >= c0 && i < c1;
  return m;
}

static double line_len(const ih_polyline *l) {
  double s = 0;
  for (size_t k = 0; k + 1 < l->n; k++)
    s += hypot(l->xy[2 * k + 2] - l->xy[2 * k], l->xy[2 * k + 3] - l->xy[2 * k + 1]);
  return s;
}

static void test_clip(void) {
  double h[] = {5.5, 30.3, 30.1, 30.3, 90.2, 30.3}, d[] = {5, 5, 50, 30, 95, 55};
  double ring[2 * 5] = {30, 20, 40, 20, 40, 30, 30, 30, 30, 20};
  ih_polyline ls[3] = {{2.5, 0, 3, h}, {7.5, 0, 3, d}, {12.5, 1, 5, ring}};
  ih_contour_set set = {3, ls, 5, 0, NULL};
  ih_raster m = column_mask(20, 60);
  ih_contour_set out;
  size_t *src;
  CHECK(ih_carto_clip_lines(&set, &m, 16.5, &out, &src, NULL) == IH_OK);
  CHECK_MSG(out.count == 3, "%zu pieces", out.count);
  if (out.count == 3) {
    const ih_polyline *a = &out.lines[0], *b = &out.lines[1], *c = &out.lines[2];
    CHECK(src[0] == 0 && src[1] == 1 && src[2] == 2);
    CHECK(!a->closed && a->level == 2.5 && a->n == 3);
    CHECK_NEAR(a->xy[0], 20, 1e-12);
    CHECK_NEAR(a->xy[2 * a->n - 2], 60, 1e-12);
    CHECK(a->xy[1] == 30.3 && a->xy[2] == 30.1); /* the vertex inside is kept as is */
    /* the diagonal: y = 5 + (x - 5) * 25 / 45 up to (50, 30), then 30 + (x - 50) * 25 / 45 */
    CHECK_NEAR(b->xy[0], 20, 1e-12);
    CHECK_NEAR(b->xy[1], 5 + 15 * 25.0 / 45, 1e-12);
    CHECK_NEAR(b->xy[2 * b->n - 2], 60, 1e-12);
    CHECK_NEAR(b->xy[2 * b->n - 1], 30 + 10 * 25.0 / 45, 1e-12);
    CHECK(c->closed && c->n == 5 && c->level == 12.5); /* the ring inside */
  }
  ih_contour_set_free(&out);
  free(src);
  /* only 10 m inside: below the minimum length */
  ih_raster_free(&m);
  m = column_mask(20, 30);
  CHECK(ih_carto_clip_lines(&set, &m, 16.5, &out, NULL, NULL) == IH_OK);
  CHECK_MSG(out.count == 0, "%zu pieces", out.count);
  ih_contour_set_free(&out);
  CHECK(ih_carto_clip_lines(&set, &m, 5, &out, NULL, NULL) == IH_OK);
  CHECK(out.count == 2); /* 10 m of each line; the ring's west side x = 30 is in cell 30, out */
  if (out.count == 2) CHECK_NEAR(line_len(&out.lines[0]), 10, 1e-12);
  ih_contour_set_free(&out);
  ih_raster_free(&m);
  /* a circle of radius 15 round (60, 30) starting at its east point, the mask x >= 60 */
  size_t n = 200;
  double *cxy = malloc(2 * (n + 1) * sizeof *cxy);
  for (size_t k = 0; k <= n; k++) {
    double a = 2 * IH_PI * (double)(k % n) / (double)n;
    cxy[2 * k] = 60 + 15 * cos(a), cxy[2 * k + 1] = 30 + 15 * sin(a);
  }
  ih_polyline cl = {2.5, 1, n + 1, cxy};
  ih_contour_set cset = {1, &cl, 5, 0, NULL};
  m = column_mask(60, 100);
  CHECK(ih_carto_clip_lines(&cset, &m, 16.5, &out, NULL, NULL) == IH_OK);
  CHECK_MSG(out.count == 1, "half circle: %zu pieces", out.count);
  if (out.count == 1) {
    const ih_polyline *p = &out.lines[0];
    CHECK(!p->closed);
    CHECK_NEAR(p->xy[0], 60, 1e-9);
    CHECK_NEAR(p->xy[1], 15, 1e-9);
    CHECK_NEAR(p->xy[2 * p->n - 2], 60, 1e-9);
    CHECK_NEAR(p->xy[2 * p->n - 1], 45, 1e-9);
    CHECK_NEAR(line_len(p), IH_PI * 15, 0.01 * IH_PI * 15);
    for (size_t k = 0; k < p->n; k++) CHECK(p->xy[2 * k] >= 60 - 1e-9);
  }
  ih_contour_set_free(&out);
  /* NaN cells are outside */
  for (size_t q = 0; q < 100 * 60; q++) m.z[q] = m.z[q] ? NAN : 0;
  CHECK(ih_carto_clip_lines(&cset, &m, 0, &out, NULL, NULL) == IH_OK && out.count == 0);
  ih_contour_set_free(&out);
  ih_raster_free(&m);
  free(cxy);
}

/* ---- the whole stage with an error callback ---- */

static double cone(double x, double y, const void *ctx) {
  (void)ctx;
  return 140 - 0.35 * hypot(x - 5050.3, y - 6049.6);
}

typedef struct cb_state {
  int calls, bad;
  size_t main_lines, half_lines;
  double cx, cy, r;
} cb_state;

static ih_status error_cb(void *user, const ih_contour_set *set, const ih_raster *dem, ih_raster *out,
                          ih_error *err) {
  cb_state *s = user;
  s->calls++;
  size_t half = 0, main = 0;
  for (size_t i = 0; i < set->count; i++) {
    double t = set->lines[i].level / 5, f = t - floor(t);
    if (fabs(f - 0.5) < 1e-9) half++;
    else if (f < 1e-9 || f > 1 - 1e-9) main++;
    if (i && set->lines[i].level < set->lines[i - 1].level) s->bad++; /* sorted */
  }
  if (main != s->main_lines || (half != 0 && half != s->half_lines)) s->bad++;
  if (s->r < 0) return ih_fail(err, IH_ERR_CANCELLED, "synthetic failure");
  ih_status st = ih_raster_alloc(out, dem->nx, dem->ny, dem->x0, dem->y0, dem->dx, dem->dy, NULL, err);
  if (st) return st;
  for (size_t j = 0; j < dem->ny; j++)
    for (size_t i = 0; i < dem->nx; i++) {
      double x = dem->x0 + (i + 0.5) * dem->dx, y = dem->y0 - (j + 0.5) * dem->dy;
      /* without form lines the error is 2 m inside the disk, with them 0 everywhere */
      out->z[j * dem->nx + i] = (half == 0 && hypot(x - s->cx, y - s->cy) < s->r) ? 2.0f : 0.0f;
    }
  return IH_OK;
}

static void test_build(void) {
  ih_raster dem = make_grid(100, 100, 5000, 6100, 1.0, cone, NULL);
  keep_off_levels(&dem, 0, 2.5);
  ih_contour_options co;
  ih_contour_options_default(&co);
  ih_contour_set cs, half;
  ih_error err = {0};
  CHECK(ih_contours_extract(&dem, &co, &cs, &err) == IH_OK);
  co.interval = 2.5;
  CHECK(ih_contours_extract(&dem, &co, &half, &err) == IH_OK);
  cb_state s = {0, 0, cs.count, 0, 5030, 6030, 20};
  for (size_t i = 0; i < half.count; i++) s.half_lines += fmod(half.lines[i].level, 5) != 0;
  CHECK(s.half_lines > 3);
  ih_carto_formline_input fi = {&half, error_cb, &s, NULL, NULL};
  ih_carto_set out;
  ih_carto_stats st;
  CHECK(ih_carto_build(&cs, &dem, &fi, NULL, &out, &st, &err) == IH_OK);
  CHECK(s.calls == 2 && s.bad == 0);
  size_t nform = 0;
  for (size_t i = 0; i < out.count; i++) {
    const ih_carto_feature *f = &out.features[i];
    if (f->kind != IH_CARTO_FORM_LINE) continue;
    nform++;
    CHECK(!strcmp(f->code, "103"));
    CHECK(fmod(f->level, 5) == 2.5 && f->source < half.count && half.lines[f->source].level == f->level);
    /* inside the disk of worsening (closing and opening keep a disk of radius 20; one
     * pixel for the cell edges, the Bezier error for the curve) */
    for (size_t k = 0; k < f->n; k++) {
      if (k && (f->v[k - 1].flags & 1)) continue; /* a control point */
      if (k > 1 && (f->v[k - 2].flags & 1)) continue;
      CHECK_MSG(hypot(f->v[k].x - s.cx, f->v[k].y - s.cy) <= s.r + 2.5, "form line vertex %g from the centre",
                hypot(f->v[k].x - s.cx, f->v[k].y - s.cy));
    }
  }
  CHECK(nform > 0 && st.form_lines == nform);
  /* the precomputed route: the same error rasters given directly */
  cb_state s2 = s;
  ih_raster ew, ewo;
  CHECK(error_cb(&s2, &half, &dem, &ew, &err) == IH_OK); /* half lines present: "with" */
  CHECK(error_cb(&s2, &cs, &dem, &ewo, &err) == IH_OK);
  ih_carto_formline_input fi2 = {&half, NULL, NULL, &ew, &ewo};
  ih_carto_set out2;
  CHECK(ih_carto_build(&cs, &dem, &fi2, NULL, &out2, NULL, &err) == IH_OK);
  CHECK(out2.count == out.count);
  for (size_t i = 0; i < out.count && i < out2.count; i++) {
    CHECK(out.features[i].kind == out2.features[i].kind && out.features[i].n == out2.features[i].n);
    int same = out.features[i].n == out2.features[i].n;
    for (size_t k = 0; same && k < out.features[i].n; k++) {
      const ih_carto_vertex *p = &out.features[i].v[k], *q = &out2.features[i].v[k];
      same = p->x == q->x && p->y == q->y && p->flags == q->flags;
    }
    CHECK(same);
  }
  ih_carto_set_free(&out2);
  ih_carto_set_free(&out);
  /* a raster on another grid, a failing callback, no rasters at all */
  ih_raster small = zero_raster(10, 10, 1, 1);
  ih_carto_formline_input fi3 = {&half, NULL, NULL, &small, &ewo};
  CHECK(ih_carto_build(&cs, &dem, &fi3, NULL, &out, NULL, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "grid") != NULL);
  s.r = -1;
  CHECK(ih_carto_build(&cs, &dem, &fi, NULL, &out, NULL, &err) == IH_ERR_CANCELLED);
  CHECK(strstr(err.message, "form lines") != NULL && strstr(err.message, "synthetic failure") != NULL);
  ih_carto_formline_input fi4 = {&half, NULL, NULL, NULL, NULL};
  CHECK(ih_carto_build(&cs, &dem, &fi4, NULL, &out, NULL, &err) == IH_ERR_ARG);
  ih_raster_free(&small);
  ih_raster_free(&ew);
  ih_raster_free(&ewo);
  ih_contour_set_free(&cs);
  ih_contour_set_free(&half);
  ih_raster_free(&dem);
}

int main(void) {
  test_mask_brute();
  test_mask_shapes();
  test_clip();
  test_build();
  return check_summary();
}
