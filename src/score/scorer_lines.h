/* src/score/scorer_lines.h: the scorer's contour set, raw and simplified, and its local
 * update (scorer_lines.c). */
#ifndef IH_SCORER_LINES_H
#define IH_SCORER_LINES_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/contour.h"
#include "isohyp/raster.h"
#include "isohyp/score.h"

typedef struct sc_line {
  double level;
  int closed;
  size_t n;
  double *xy; /* owned */
} sc_line;

typedef struct sc_lines {
  size_t n, cap;
  sc_line *raw, *simp; /* line i: its marching-squares and its simplified geometry */
  ih_contour_set view; /* the simplified lines as a set (lines array owned, xy borrowed),
                          sorted by level, without those under epsilon (as
                          ih_contours_simplify drops them) */
  double epsilon;      /* the simplification tolerance */
} sc_lines;

/* A deep copy of src into dst (zeroed first). 0, or -1 when out of memory (dst empty). */
int ih__sc_lines_copy(sc_lines *dst, const sc_lines *src);

/* C(A) from scratch (A on T's grid). */
ih_status ih__sc_lines_full(sc_lines *L, const ih_raster *T, const float *A, const ih_score_options *o,
                            ih_error *err);

/* A differs from the A of L only at samples [si0, si1] x [sj0, sj1] (inclusive). scratch:
 * nx*ny floats. Returns 1 when L now holds C(A), 0 when the change cannot be done locally
 * (L unchanged: call ih__sc_lines_full), -1 on failure (*st, err). */
int ih__sc_lines_update(sc_lines *L, const ih_raster *T, const float *A, float *scratch,
                        size_t si0, size_t sj0, size_t si1, size_t sj1, const ih_score_options *o,
                        ih_status *st, ih_error *err);

void ih__sc_lines_free(sc_lines *L);

#endif
