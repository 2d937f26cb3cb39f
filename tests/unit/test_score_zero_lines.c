/* tests/unit/test_score_zero_lines.c: the score with no contour line at all (a flat DEM
 * between two levels; an empty contour set): ih_score_dem, ih_score_contours and the
 * incremental scorer (src/score/scorer.c, scorer_lines.c) give a finite score with 0
 * lines, and a re-score that makes a first line appear works. With no line, I is the
 * ghosts' interpolation of the DEM's own border values, so for a flat DEM mse is 0 and
 * S = 0 up to rounding (independent: T is constant, and so is every ghost). Run under the sanitizer
 * build (-DIH_SANITIZE=ON): zero lines used to pass NULL to memcpy (scorer_lines.c) and
 * qsort (contour_read.c, see test_omap_read.c), which UBSan reports. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/contour.h"
#include "isohyp/score.h"

int main(void) {
  enum { N = 32 };
  static float z[N * N], a[N * N];
  for (int k = 0; k < N * N; k++) z[k] = 7.25f;
  ih_raster T = {N, N, 1000, 2000, 1, 1, z, 0, 0, NULL};
  ih_score_options o;
  ih_score_options_default(&o);
  ih_error err = {0};
  ih_score s;

  ih_status st = ih_score_dem(&T, NULL, &o, &s, NULL, &err);
  CHECK_MSG(st == IH_OK && s.lines == 0 && s.S < 1e-20 && s.mse < 1e-20, "score_dem: %d %s, %zu lines, S %g",
            st, err.message, s.lines, s.S);

  ih_contour_set empty = {0, NULL, 5, 0, NULL};
  st = ih_score_contours(&T, &empty, &o, &s, NULL, &err);
  CHECK_MSG(st == IH_OK && s.lines == 0 && s.S < 1e-20, "score_contours: %d %s, S %g", st,
            err.message, s.S);

  ih_scorer *sc = NULL;
  st = ih_scorer_new(&T, &o, &sc, &err);
  CHECK_MSG(st == IH_OK, "scorer_new: %s", err.message);
  if (sc) {
    st = ih_scorer_score(sc, z, &s, &err);
    CHECK_MSG(st == IH_OK && s.lines == 0 && s.S < 1e-20, "scorer: %d %s, %zu lines, S %g", st,
              err.message, s.lines, s.S);
    memcpy(a, z, sizeof a); /* a knoll up to 12 in the middle: lines appear */
    for (int j = 12; j < 20; j++)
      for (int i = 12; i < 20; i++) a[j * N + i] = 12;
    st = ih_scorer_rescore(sc, a, 10, 10, 12, 12, &s, &err);
    CHECK_MSG(st == IH_OK && s.lines >= 1 && isfinite(s.S) && s.S > 0, "rescore: %d %s, %zu lines, S %g",
              st, err.message, s.lines, s.S);
    st = ih_scorer_rescore(sc, z, 10, 10, 12, 12, &s, &err); /* and gone again */
    CHECK_MSG(st == IH_OK && s.lines == 0 && s.S < 1e-20, "rescore back: %d %s, %zu lines, S %g", st,
              err.message, s.lines, s.S);
    ih_scorer_free(sc);
  }
  return check_summary();
}
