/* tests/unit/test_score_direction.c: a line's direction must not change the score where
 * its neighbours tell its higher side (isohyp/score.h, "Gradient at a contour vertex";
 * issue 16: `isohyp score` orients a file's lines by the DEM, and on flat ground one line
 * turned the other way changed a whole area's mse from 0.098 to 0.398).
 *
 * T is the plane z = 0.1 x (1 m cells, 120 x 60), C its exact isolines at 2.5, 5, 7.5 and
 * 10 m: straight lines x = 25, 50, 75, 100 running north (higher ground, east, on their
 * right, contour.h). Reversing the line at 5 m gives the same set of sites and, with the
 * neighbours' rule, the same gradients, hence the same S to rounding; the rule before it
 * (the direction always the line's) gave that line min_slope pointing downhill and a mse
 * many times larger (the test fails there). A lone line on flat ground, whose other
 * neighbours are only the ghosts at its own height, keeps the direction it has (nothing
 * else tells): min_slope along its right makes an error (mse > 0), and reversed, the
 * mirror image of it about the line in the middle of the grid (the same mse).
 * Independent of the implementation: the plane's own isolines are exact, and the score
 * of the set read forwards is the reference for the set with one line reversed. */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "isohyp/score.h"

enum { NX = 120, NY = 60 };

static void vline(ih_polyline *L, double *xy, double x, double level, int north) {
  for (int k = 0; k <= NY; k++) {
    double y = north ? 0.25 + (double)k * (NY - 1.5) / NY : NY - 1.25 - (double)k * (NY - 1.5) / NY;
    xy[2 * k] = x, xy[2 * k + 1] = y; /* inside the rectangle of cell centres, 0.5 .. 59.5 */
  }
  L->level = level, L->closed = 0, L->n = NY + 1, L->xy = xy;
}

static double score(const ih_raster *T, ih_polyline *L, size_t n, double *mse) {
  ih_contour_set C = {n, L, 2.5, 0, NULL};
  ih_score_options o;
  ih_score_options_default(&o);
  o.interval = 2.5;
  ih_score s;
  ih_error err;
  CHECK(ih_score_contours(T, &C, &o, &s, NULL, &err) == IH_OK);
  *mse = s.mse;
  return s.S;
}

int main(void) {
  ih_raster T;
  ih_error err;
  CHECK(ih_raster_alloc(&T, NX, NY, 0, NY, 1, 1, NULL, &err) == IH_OK);
  for (int j = 0; j < NY; j++)
    for (int i = 0; i < NX; i++) T.z[j * NX + i] = (float)(0.1 * (i + 0.5));

  static double xy[5][2 * (NY + 1)];
  ih_polyline L[4];
  for (int k = 0; k < 4; k++) vline(&L[k], xy[k], 25.0 * (k + 1), 2.5 * (k + 1), 1);
  double mse_f, mse_r;
  double S_f = score(&T, L, 4, &mse_f);
  vline(&L[1], xy[4], 50, 5, 0); /* the 5 m line, running south */
  double S_r = score(&T, L, 4, &mse_r);
  printf("plane, four lines: S %.12g (mse %.12g) forwards, %.12g (mse %.12g) with the 5 m line "
         "reversed\n", S_f, mse_f, S_r, mse_r);
  CHECK(mse_f < 0.05); /* the four lines convey the plane (a quarter interval squared: 0.39) */
  CHECK_NEAR(S_r, S_f, 1e-9 * S_f + 1e-12);
  CHECK_NEAR(mse_r, mse_f, 1e-9 * mse_f + 1e-12);

  /* the line's direction where nothing else tells: T = 5 everywhere, one line at 5 m in
   * the middle with only the ghosts (5 m) as other neighbours */
  for (size_t c = 0; c < (size_t)NX * NY; c++) T.z[c] = 5;
  ih_polyline one;
  vline(&one, xy[0], 60, 5, 1);
  double m1, m2;
  double S1 = score(&T, &one, 1, &m1);
  vline(&one, xy[0], 60, 5, 0);
  double S2 = score(&T, &one, 1, &m2);
  printf("flat, one line: mse %.9g forwards, %.9g backwards\n", m1, m2);
  /* min_slope pulls each side one way: the mirror image of the error, the same mse */
  CHECK(m1 > 0);
  CHECK_NEAR(m2, m1, 1e-6 * m1);
  CHECK_NEAR(S2, S1, 1e-6 * S1);
  ih_raster_free(&T);
  return check_summary();
}
