/* tests/unit/test_cluster_cut.c: ih_contours_cut_box (src/cluster/core_cut.c) against
 * closed forms. A regular 720-gon of radius 10 around (1, 1) (perimeter 7200·r·sin(π/720))
 * and an open zig-zag line are cut by the four unit cores [0,1)×[0,1) ... of a 2 × 2 grid
 * with corners at (0,0) and (2,2) grown far enough to hold them: the pieces' lengths sum
 * to the length inside each box, computed independently by clipping each segment with
 * the box's half-planes in closed form; every cut end lies on a box edge and has a
 * bit-identical partner end in the neighbouring box; a small ring (bounding box below
 * `whole`) lands whole in exactly one box, the one holding its centre. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/cluster.h"
#include "isohyp/contour.h"

#define NPOLY 720

static double seg_len_in_box(const double *p, const double *q, const double *b) {
  /* the closed-form length of p->q inside the box: clip t to each slab */
  double t0 = 0, t1 = 1, d[2] = {q[0] - p[0], q[1] - p[1]};
  for (int a = 0; a < 2; a++) {
    double lo = b[a], hi = b[a + 2];
    if (d[a] == 0) {
      if (p[a] < lo || p[a] > hi) return 0;
      continue;
    }
    double ta = (lo - p[a]) / d[a], tb = (hi - p[a]) / d[a];
    if (ta > tb) { double t = ta; ta = tb; tb = t; }
    if (ta > t0) t0 = ta;
    if (tb < t1) t1 = tb;
  }
  return t1 > t0 ? (t1 - t0) * hypot(d[0], d[1]) : 0;
}

static double line_len(const ih_polyline *l) {
  double s = 0;
  for (size_t v = 1; v < l->n; v++) s += hypot(l->xy[2 * v] - l->xy[2 * v - 2], l->xy[2 * v + 1] - l->xy[2 * v - 1]);
  return s;
}

static void make_set(ih_contour_set *s, double small_r) {
  /* line 0: the 720-gon (closed, n = NPOLY + 1); line 1: a zig-zag; line 2: a small ring */
  size_t nz = 41, nsm = 17;
  s->count = 3;
  s->lines = calloc(3, sizeof *s->lines);
  s->pool_ = calloc(2 * (NPOLY + 1 + nz + nsm), sizeof(double));
  double *xy = s->pool_;
  s->lines[0] = (ih_polyline){5, 1, NPOLY + 1, xy};
  for (size_t k = 0; k <= NPOLY; k++) {
    double a = 2 * M_PI * (double)(k % NPOLY) / NPOLY;
    xy[2 * k] = 1 + 10 * cos(a);
    xy[2 * k + 1] = 1 + 10 * sin(a);
  }
  xy += 2 * (NPOLY + 1);
  s->lines[1] = (ih_polyline){5, 0, nz, xy};
  for (size_t k = 0; k < nz; k++) {
    xy[2 * k] = -3 + 0.17 * (double)k;
    xy[2 * k + 1] = 1 + ((k % 2) ? 0.8 : -0.7) + 0.01 * (double)k;
  }
  xy += 2 * nz;
  s->lines[2] = (ih_polyline){10, 1, nsm, xy};
  for (size_t k = 0; k < nsm; k++) {
    double a = 2 * M_PI * (double)(k % (nsm - 1)) / (double)(nsm - 1);
    xy[2 * k] = 1.3 + small_r * cos(a);
    xy[2 * k + 1] = 0.9 + small_r * sin(a);
  }
}

static int on_edge(const double *b, double x, double y) {
  return x == b[0] || x == b[2] || y == b[1] || y == b[3];
}

int main(void) {
  /* four cores of a 2 x 2 grid, the outer ones reaching far out so that together they hold
   * everything: x edges -20 | 1 | 20 */
  const double boxes[4][4] = {{-20, -20, 1, 1}, {1, -20, 20, 1}, {-20, 1, 1, 20}, {1, 1, 20, 20}};
  ih_contour_set orig;
  make_set(&orig, 0.2);
  ih_contour_set cut[4];
  double total = 0;
  for (int b = 0; b < 4; b++) {
    make_set(&cut[b], 0.2);
    ih_error err = {0};
    CHECK(ih_contours_cut_box(&cut[b], boxes[b], 1.0, &err) == IH_OK);
    /* lengths: per level, pieces against the closed form */
    for (int lev = 0; lev < 2; lev++) {
      double got = 0, want = 0;
      for (size_t k = 0; k < cut[b].count; k++)
        if ((lev == 0) == (cut[b].lines[k].level == 5)) got += line_len(&cut[b].lines[k]);
      for (size_t k = 0; k < orig.count; k++) {
        const ih_polyline *l = &orig.lines[k];
        if ((lev == 0) != (l->level == 5)) continue;
        if (lev == 1) { /* the small ring: whole in the box holding its centre (1.3, 0.9) */
          int holds = 1.3 >= boxes[b][0] && 1.3 < boxes[b][2] && 0.9 >= boxes[b][1] && 0.9 < boxes[b][3];
          if (holds) want += line_len(l);
          continue;
        }
        for (size_t v = 1; v < l->n; v++) want += seg_len_in_box(&l->xy[2 * v - 2], &l->xy[2 * v], boxes[b]);
      }
      CHECK_MSG(fabs(got - want) < 1e-9, "box %d level %d: %.12g vs %.12g", b, lev, got, want);
      total += got;
    }
    /* every open piece's ends lie in the box, and cut ends on its edge */
    for (size_t k = 0; k < cut[b].count; k++) {
      const ih_polyline *l = &cut[b].lines[k];
      if (l->closed) continue;
      for (int e = 0; e < 2; e++) {
        double x = l->xy[e ? 2 * (l->n - 1) : 0], y = l->xy[e ? 2 * (l->n - 1) + 1 : 1];
        int is_orig_end = (x == orig.lines[1].xy[0] && y == orig.lines[1].xy[1]) ||
                          (x == orig.lines[1].xy[2 * (orig.lines[1].n - 1)] &&
                           y == orig.lines[1].xy[2 * (orig.lines[1].n - 1) + 1]);
        CHECK_MSG(is_orig_end || on_edge(boxes[b], x, y), "box %d piece %zu end %d (%.17g %.17g) not on an edge", b, k, e, x, y);
      }
    }
  }
  double whole = 0;
  for (size_t k = 0; k < orig.count; k++) whole += line_len(&orig.lines[k]);
  CHECK_NEAR(total, whole, 1e-9);
  CHECK_NEAR(line_len(&orig.lines[0]), 2 * NPOLY * 10 * sin(M_PI / NPOLY), 1e-9);
  /* every cut end on an inner edge (x = 1 or y = 1) has a bit-identical end in another box */
  int ends = 0, matched = 0;
  for (int b = 0; b < 4; b++)
    for (size_t k = 0; k < cut[b].count; k++) {
      const ih_polyline *l = &cut[b].lines[k];
      if (l->closed) continue;
      for (int e = 0; e < 2; e++) {
        double x = l->xy[e ? 2 * (l->n - 1) : 0], y = l->xy[e ? 2 * (l->n - 1) + 1 : 1];
        if (x != 1 && y != 1) continue;
        ends++;
        int found = 0;
        for (int c = 0; c < 4 && !found; c++) {
          if (c == b) continue;
          for (size_t m = 0; m < cut[c].count && !found; m++) {
            const ih_polyline *o = &cut[c].lines[m];
            if (o->closed) continue;
            for (int f = 0; f < 2; f++)
              if (o->xy[f ? 2 * (o->n - 1) : 0] == x && o->xy[f ? 2 * (o->n - 1) + 1 : 1] == y) found = 1;
          }
        }
        matched += found;
      }
    }
  CHECK(ends >= 8);
  CHECK_MSG(matched == ends, "%d of %d cut ends have a partner", matched, ends);
  /* the small ring is in exactly one box, closed */
  int rings = 0;
  for (int b = 0; b < 4; b++)
    for (size_t k = 0; k < cut[b].count; k++) rings += cut[b].lines[k].level == 10 && cut[b].lines[k].closed;
  CHECK(rings == 1);
  for (int b = 0; b < 4; b++) ih_contour_set_free(&cut[b]);
  ih_contour_set_free(&orig);
  return check_summary();
}
