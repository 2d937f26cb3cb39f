/* isohyp/hillshade.h: a shaded-relief image of a DEM, for previews under the contours.
 *
 * Horn's (1981) 3x3 gradient and Lambert shading under a distant light, the model of
 * GDAL's `gdaldem hillshade` (its default algorithm, without -combined/-multidirectional):
 *   p = dz/dx (east), q = dz/dy (north) from Horn's 1-2-1 weighted differences,
 *   shade = (sin(alt) - z*p*sin(az)*cos(alt) - z*q*cos(az)*cos(alt)) / sqrt(1 + z²(p²+q²))
 * with az the light's azimuth clockwise from north, alt its altitude, z = z_factor/scale;
 * the value is 1 + 254*shade rounded (1 where shade <= 0). A cell on the edge of the grid,
 * or with a missing cell among its 8 neighbours, or missing itself, gets 0 (no data),
 * as gdaldem does without -compute_edges. tests/unit/test_hillshade.c compares the
 * result with GDAL's own (GDALDEMProcessing) on the shared DTM.
 */
#ifndef ISOHYP_HILLSHADE_H
#define ISOHYP_HILLSHADE_H

#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_hillshade_options {
  double azimuth;  /* degrees clockwise from north (315: light from the north-west) */
  double altitude; /* degrees above the horizon (45) */
  double z_factor; /* vertical exaggeration (1) */
  double scale;    /* horizontal units per vertical unit (1; 111120 for degrees over metres,
                      as gdaldem -s) */
  int threads;     /* <= 0: all cores */
} ih_hillshade_options;

void ih_hillshade_options_default(ih_hillshade_options *o);

/* Shade dem into out (dem->nx * dem->ny bytes, caller's memory, row 0 north). opt may be
 * NULL (the defaults). IH_ERR_ARG for bad options or an empty DEM. */
ih_status ih_hillshade(const ih_raster *dem, const ih_hillshade_options *opt, uint8_t *out,
                       ih_error *err);

/* The slope in degrees (0..90) from the same Horn gradient, as `gdaldem slope` computes
 * it (src/dem/slope.c): atan(sqrt(p² + q²)); NaN on the edge and where a cell or one of
 * its 8 neighbours is missing. scale: horizontal units per vertical unit (1; as gdaldem
 * -s). out: nx * ny floats (caller's memory). threads <= 0: all cores. */
ih_status ih_slope(const ih_raster *dem, double scale, int threads, float *out, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
