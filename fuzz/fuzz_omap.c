/* fuzz/fuzz_omap.c: libFuzzer target for the OpenOrienteering Mapper (.omap / .xmap XML)
 * contour reader of src/contour/contour_read.c (ih__omap_contours_parse, the path of
 * `isohyp score DEM MAP.omap`): any input must be read or refused cleanly (no crash, no
 * unbounded recursion, stack, memory or time; no entity expansion, DTD or network
 * load). The lines read are clipped to a 64 x 64 DEM of 16 m pixels around the origin
 * (a tilted plane), where the seeds of fuzz/corpus/fuzz_omap/ put their objects; every
 * vertex handed back must be finite and inside the DEM's pixel-centre rectangle. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "isohyp/contour.h"
#include "contour/contour_internal.h"

enum { N = 64 };
static float z[N * N];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (z[1] == 0)
    for (int j = 0; j < N; j++)
      for (int i = 0; i < N; i++) z[j * N + i] = 100.0f + 0.5f * (float)i - 0.25f * (float)j;
  ih_raster dem = {N, N, -512.0, 512.0, 16.0, 16.0, z, 0, 0, NULL};
  ih_contour_set set;
  ih_error err;
  if (ih__omap_contours_parse((const char *)data, size, "fuzz.omap", &dem, 5.0, 0.0, &set, NULL,
                              &err))
    return 0;
  double lo = -512.0 + 8.0, hi = 512.0 - 8.0;
  for (size_t l = 0; l < set.count; l++)
    for (size_t k = 0; k < set.lines[l].n; k++) {
      double x = set.lines[l].xy[2 * k], y = set.lines[l].xy[2 * k + 1];
      if (!isfinite(x) || !isfinite(y) || x < lo - 1e-6 || x > hi + 1e-6 || y < lo - 1e-6 ||
          y > hi + 1e-6)
        abort();
    }
  ih_contour_set_free(&set);
  return 0;
}
