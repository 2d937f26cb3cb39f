/* tests/unit/test_score_scorer.c: the incremental scorer (ih_scorer, src/score/scorer.c)
 * against the one-shot score. On an analytic terrain (no shared data needed): the first
 * score equals ih_score_dem; after each of a series of local changes of A (bumps and
 * pits of ±0.6 m in 17 x 17 windows, some creating or removing closed contours) the
 * scorer's contours are those of ih_contours_extract + ih_contours_simplify of the changed
 * A vertex for vertex, the re-score equals ih_score_dem within 1e-9 relative, and so does its
 * interpolation cell by cell; most of them re-contour locally (ih_scorer_last_local); a
 * cliff (lines closer than 2 epsilon) takes the whole-tile path and still agrees; an
 * unchanged window re-evaluates no cell; the cells re-evaluated are a fraction of the
 * tile; a window outside the grid is refused. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/score.h"

/* The same lines, vertex for vertex (both sorted by level, then first vertex)? */
static int cmp_line(const void *a, const void *b) {
  const ih_polyline *x = a, *y = b;
  if (x->level != y->level) return x->level < y->level ? -1 : 1;
  if (x->xy[0] != y->xy[0]) return x->xy[0] < y->xy[0] ? -1 : 1;
  return (x->xy[1] > y->xy[1]) - (x->xy[1] < y->xy[1]);
}
static int same_lines(const ih_contour_set *a, const ih_contour_set *b) {
  if (a->count != b->count) return 0;
  ih_polyline *p = malloc((a->count + 1) * sizeof *p), *q = malloc((a->count + 1) * sizeof *q);
  memcpy(p, a->lines, a->count * sizeof *p);
  memcpy(q, b->lines, b->count * sizeof *q);
  qsort(p, a->count, sizeof *p, cmp_line);
  qsort(q, b->count, sizeof *q, cmp_line);
  int ok = 1;
  for (size_t i = 0; i < a->count && ok; i++)
    ok = p[i].n == q[i].n && p[i].closed == q[i].closed && p[i].level == q[i].level &&
         !memcmp(p[i].xy, q[i].xy, 2 * p[i].n * sizeof *p[i].xy);
  free(p), free(q);
  return ok;
}

static uint64_t rng = 0x2545F4914F6CDD1DULL;

int main(void) {
  size_t nx = 180, ny = 150, nc = nx * ny;
  ih_raster T;
  ih_error err;
  if (ih_raster_alloc(&T, nx, ny, 400000, 6000000, 0.5, 0.5, NULL, &err)) return 1;
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      double x = i * 0.5, y = j * 0.5;
      double z = 100 + 0.05 * x + 6 * exp(-((x - 30) * (x - 30) + (y - 40) * (y - 40)) / 200) -
                 4 * exp(-((x - 65) * (x - 65) + (y - 20) * (y - 20)) / 120) + 1.5 * sin(x / 6) * cos(y / 9);
      T.z[j * nx + i] = (float)z;
    }
  ih_score_options o;
  ih_score_options_default(&o);
  o.interval = 1.0;
  ih_scorer *sc;
  CHECK(ih_scorer_new(&T, &o, &sc, &err) == IH_OK);
  ih_score a, b;
  float *A = malloc(nc * sizeof *A), *I = malloc(nc * sizeof *I);
  memcpy(A, T.z, nc * sizeof *A);
  CHECK(ih_scorer_score(sc, A, &a, &err) == IH_OK);
  CHECK(ih_score_dem(&T, A, &o, &b, NULL, &err) == IH_OK);
  CHECK_NEAR(a.S, b.S, 1e-12 * b.S);
  CHECK(a.lines == b.lines && a.sites == b.sites && a.cells == nc);
  CHECK(ih_scorer_cells_updated(sc) == nc);
  /* nothing changed */
  CHECK(ih_scorer_rescore(sc, A, 10, 10, 5, 5, &b, &err) == IH_OK);
  CHECK(ih_scorer_cells_updated(sc) == 0);
  CHECK(b.S == a.S);
  size_t upd = 0, worst = 0, nlocal = 0;
  double maxrel = 0, maxI = 0;
  int N = 25;
  for (int k = 0; k < N; k++) {
    size_t ci = 9 + (size_t)(test_urand(&rng) * (nx - 18)), cj = 9 + (size_t)(test_urand(&rng) * (ny - 18));
    double amp = (test_urand(&rng) < 0.5 ? -1 : 1) * 0.6;
    for (size_t j = cj - 8; j <= cj + 8; j++)
      for (size_t i = ci - 8; i <= ci + 8; i++) {
        double r2 = ((double)i - ci) * ((double)i - ci) + ((double)j - cj) * ((double)j - cj);
        A[j * nx + i] += (float)(amp * exp(-r2 / 12));
      }
    if (ih_scorer_rescore(sc, A, ci - 8, cj - 8, 17, 17, &a, &err) ||
        ih_score_dem(&T, A, &o, &b, I, &err)) {
      CHECK_MSG(0, "%s", err.message);
      break;
    }
    double rel = fabs(a.S - b.S) / b.S;
    if (rel > maxrel) maxrel = rel;
    const double *J = ih_scorer_interpolation(sc);
    for (size_t c = 0; c < nc; c++)
      if (fabs(J[c] - I[c]) > maxI) maxI = fabs(J[c] - I[c]);
    CHECK(a.lines == b.lines && a.sites == b.sites);
    CHECK(ih_scorer_contours(sc)->count == b.lines);
    {
      ih_contour_options co;
      ih_contour_options_default(&co);
      co.interval = o.interval;
      ih_raster RA = T;
      RA.z = A;
      ih_contour_set F;
      CHECK(ih_contours_extract(&RA, &co, &F, &err) == IH_OK);
      CHECK(ih_contours_simplify(&F, o.simplify, NULL, &err) == IH_OK);
      CHECK_MSG(same_lines(ih_scorer_contours(sc), &F), "re-score %d: contours differ", k);
      if (k % 3 == 0) {
        /* a rejected change: the undo gives back exactly this state (and the next
         * re-score, checked against the one-shot score, starts from it) */
        double *J0 = malloc(nc * sizeof *J0);
        float *A2 = malloc(nc * sizeof *A2);
        memcpy(J0, J, nc * sizeof *J0);
        memcpy(A2, A, nc * sizeof *A2);
        size_t di = 9 + (size_t)(test_urand(&rng) * (nx - 18)), dj = 9 + (size_t)(test_urand(&rng) * (ny - 18));
        for (size_t j = dj - 8; j <= dj + 8; j++)
          for (size_t i = di - 8; i <= di + 8; i++) A2[j * nx + i] += 0.7f;
        ih_score c2, u;
        CHECK(ih_scorer_rescore(sc, A2, di - 8, dj - 8, 17, 17, &c2, &err) == IH_OK);
        CHECK(ih_scorer_undo(sc, &u, &err) == IH_OK);
        CHECK(u.S == a.S && u.mse == a.mse && u.energy == a.energy && u.lines == a.lines);
        CHECK(!memcmp(J0, ih_scorer_interpolation(sc), nc * sizeof *J0));
        CHECK_MSG(same_lines(ih_scorer_contours(sc), &F), "undo %d: contours differ", k);
        CHECK(ih_scorer_undo(sc, NULL, &err) == IH_ERR_ARG); /* once */
        free(J0), free(A2);
      }
      ih_contour_set_free(&F);
    }
    size_t u = ih_scorer_cells_updated(sc);
    nlocal += ih_scorer_last_local(sc);
    upd += u;
    if (u > worst) worst = u;
  }
  printf("%d re-scores (%zu with local contours): max relative difference %.3g, max |I - "
         "I_full| %.3g (float), cells re-evaluated: mean %.0f, max %zu of %zu\n",
         N, nlocal, maxrel, maxI, (double)upd / N, worst, nc);
  CHECK(nlocal >= (size_t)N * 3 / 4);
  /* a cliff: 12 levels within a cell, lines closer than 2 epsilon: the whole-tile path */
  for (size_t j = 60; j < 70; j++)
    for (size_t i = 100; i < 110; i++) A[j * nx + i] += i >= 105 ? 12.0f : 0.0f;
  CHECK(ih_scorer_rescore(sc, A, 100, 60, 10, 10, &a, &err) == IH_OK);
  CHECK(ih_scorer_last_local(sc) == 0);
  CHECK(ih_score_dem(&T, A, &o, &b, NULL, &err) == IH_OK);
  CHECK_NEAR(a.S, b.S, 1e-9 * b.S);
  /* and back: local again or not, the same as the one-shot score */
  for (size_t j = 60; j < 70; j++)
    for (size_t i = 100; i < 110; i++) A[j * nx + i] -= i >= 105 ? 12.0f : 0.0f;
  CHECK(ih_scorer_rescore(sc, A, 100, 60, 10, 10, &a, &err) == IH_OK);
  CHECK(ih_score_dem(&T, A, &o, &b, NULL, &err) == IH_OK);
  CHECK_NEAR(a.S, b.S, 1e-9 * b.S);
  CHECK(maxrel <= 1e-9);
  CHECK(maxI <= 1e-4); /* I_full went through float */
  CHECK((double)upd / N < 0.35 * nc);
  CHECK(ih_scorer_rescore(sc, A, nx - 2, 0, 5, 5, &a, &err) == IH_ERR_ARG);
  ih_scorer_free(sc);
  free(A), free(I);
  ih_raster_free(&T);
  return check_summary();
}
