/* src/method/optimize.c: placeholder until the optimiser lands (not wired anywhere). */
#include "method/method_internal.h"

ih_status ih_method_optimize_run(const ih_raster *T, const ih_method_options *o,
                                 const float *frozen, const float *weight,
                                 const unsigned char *valid, float *A, ih_method_stats *st,
                                 ih_error *err) {
  (void)T; (void)o; (void)frozen; (void)weight; (void)valid; (void)A; (void)st;
  return ih_fail(err, IH_ERR_UNSUPPORTED, "the optimize method is not built yet");
}
