/* src/score/score.c: the score S_λ(A|T) of thesis eq. 3.1 (isohyp/score.h): options,
 * the re-interpolation on a grid, and the one-shot scores of a contour set or a DEM. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "score/score_internal.h"

void ih_score_options_default(ih_score_options *o) {
  memset(o, 0, sizeof *o);
  o->interval = 5;
  o->base = 0;
  o->saddle = IH_SADDLE_MEAN;
  o->simplify = 0.1;
  o->lambda = 0.01;
  o->min_slope = NAN;
  o->exact = 0;
  o->knoll_area = IH_SCORE_KNOLL_AREA;
}

double ih_score_min_slope(const ih_score_options *o) {
  if (!isnan(o->min_slope)) return o->min_slope;
  return o->interval / IH_SCORE_FLAT_SPACING;
}

static ih_status interp_double(const ih_raster *T, const ih_contour_set *C,
                               const ih_score_options *o, double *I, size_t *sites,
                               size_t *fallbacks, ih_error *err) {
  double s;
  ih_status st = ih__sc_check(T, o, &s, err);
  if (st) return st;
  sc_sites S;
  st = ih__sc_sites_build(T, C, s, &S, err);
  if (st) return st;
  if (sites) *sites = S.n;
  st = ih__sc_interp_grid(&S, o ? o->exact : 0, NULL, I, fallbacks, err);
  ih__sc_sites_free(&S);
  return st;
}

ih_status ih_score_interpolate(const ih_raster *T, const ih_contour_set *C,
                               const ih_score_options *opt, float *out, ih_error *err) {
  ih_status st = ih__sc_check(T, opt, NULL, err);
  if (st) return st;
  size_t nc = T->nx * T->ny;
  double *I = malloc(nc * sizeof *I);
  if (!I) return ih_fail(err, IH_ERR_NOMEM, "score: out of memory (%zu cells)", nc);
  st = interp_double(T, C, opt, I, NULL, NULL, err);
  if (!st)
    for (size_t c = 0; c < nc; c++) out[c] = (float)I[c];
  free(I);
  return st;
}

ih_status ih_score_contours(const ih_raster *T, const ih_contour_set *C,
                            const ih_score_options *opt, ih_score *out, float *interp,
                            ih_error *err) {
  ih_score_options d;
  if (!opt) ih_score_options_default(&d), opt = &d;
  ih_status st = ih__sc_check(T, opt, NULL, err);
  if (st) return st;
  size_t nc = T->nx * T->ny;
  double *I = malloc(nc * sizeof *I);
  if (!I) return ih_fail(err, IH_ERR_NOMEM, "score: out of memory (%zu cells)", nc);
  memset(out, 0, sizeof *out);
  st = interp_double(T, C, opt, I, &out->sites, &out->fallbacks, err);
  if (!st) {
    double sum = 0;
    size_t cells = 0;
    for (size_t c = 0; c < nc; c++) {
      float t = T->z[c];
      if (interp) interp[c] = (float)I[c];
      if (ih_raster_missing(T, t)) continue;
      double e = (double)t - I[c];
      sum += e * e;
      cells++;
    }
    if (!cells) st = ih_fail(err, IH_ERR_EMPTY, "score: the DEM has no valid sample");
    out->cells = cells;
    out->mse = cells ? sum / (double)cells : NAN;
    out->energy = ih_score_set_energy(C, opt);
    out->lambda = opt->lambda;
    out->lines = C ? C->count : 0;
    out->S = out->mse + opt->lambda * out->energy;
    if (!st && !(isfinite(out->mse) && isfinite(out->energy) && isfinite(out->S)))
      st = ih_fail(err, IH_ERR_ARG,
                   "score: the result is not finite (mse %g, energy %g, S %g): a contour level "
                   "or a DEM value is too large for the re-interpolation (levels %g to %g)",
                   out->mse, out->energy, out->S, C && C->count ? C->lines[0].level : 0.0,
                   C && C->count ? C->lines[C->count - 1].level : 0.0);
  }
  free(I);
  return st;
}

ih_status ih__sc_contours_of(const ih_raster *T, const float *A, const ih_score_options *o,
                             ih_contour_set *C, ih_error *err) {
  ih_raster R = *T;
  if (A) R.z = (float *)A; /* read only */
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = o->interval;
  co.base = o->base;
  co.saddle = o->saddle;
  ih_status st = ih_contours_extract(&R, &co, C, err);
  if (!st && o->simplify > 0) {
    st = ih_contours_simplify(C, o->simplify, NULL, err);
    if (st) ih_contour_set_free(C);
  }
  return st;
}

ih_status ih_score_dem_contours(const ih_raster *T, const float *A, const ih_score_options *opt,
                                ih_contour_set *C, ih_error *err) {
  ih_score_options d;
  if (!opt) ih_score_options_default(&d), opt = &d;
  ih_status st = ih__sc_check(T, opt, NULL, err);
  if (st) return st;
  st = ih__sc_contours_of(T, A, opt, C, err);
  if (st) return ih_error_prefix(err, "score: contours: ");
  return IH_OK;
}

ih_status ih_score_dem(const ih_raster *T, const float *A, const ih_score_options *opt,
                       ih_score *out, float *interp, ih_error *err) {
  ih_score_options d;
  if (!opt) ih_score_options_default(&d), opt = &d;
  ih_contour_set C;
  ih_status st = ih_score_dem_contours(T, A, opt, &C, err);
  if (st) return st;
  st = ih_score_contours(T, &C, opt, out, interp, err);
  ih_contour_set_free(&C);
  return st;
}
