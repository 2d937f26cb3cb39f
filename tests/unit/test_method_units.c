/* tests/unit/test_method_units.c: ih_method_run() takes its options in metres whatever the
 * raster's units (include/isohyp/method.h). The closed-form reference is scale invariance:
 * the same terrain surveyed in US feet (x, y and z divided by 0.3048006096) must give, once
 * multiplied back, the metre survey's result; and the same terrain in a geographic grid
 * (x, y in degrees, z in metres) the metre survey's result itself. Every method is
 * invariant under a change of length unit (smoothing reads slopes dz/dx, naive a radius in
 * cells and the score's contours), so only rounding differs: float cells of ~100 m values
 * hold about 1e-5 m (naive: see the tolerance below). The test also makes the mistakes
 * ih_method_run exists to prevent (below) and checks that they differ, so that the
 * comparison can fail. */
#define _DEFAULT_SOURCE /* M_PI */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/method.h"

#define NX 160
#define NY 128
#define RES 0.5
#define FOOT 0.3048006096

/* A terrain in metres; k: the unit in metres of x, y (kxy) and z (kz). */
static void terrain(ih_raster *T, double kxy, double kz) {
  memset(T, 0, sizeof *T);
  T->nx = NX;
  T->ny = NY;
  T->x0 = 500000 / kxy;
  T->y0 = 6000000 / kxy;
  T->dx = T->dy = RES / kxy;
  T->z = malloc(NX * NY * sizeof *T->z);
  for (size_t j = 0; j < NY; j++)
    for (size_t i = 0; i < NX; i++) {
      double x = i * RES, y = j * RES;
      double z = 100 + 0.08 * x + 0.05 * y;
      z += 6 * exp(-((x - 30) * (x - 30) + (y - 25) * (y - 25)) / (2 * 8.0 * 8.0));
      z -= 3 * exp(-(y - 0.4 * x - 20) * (y - 0.4 * x - 20) / (2 * 3.0 * 3.0));
      z += 0.3 * sin(x * 0.9) * cos(y * 0.7);
      T->z[j * NX + i] = (float)(z / kz);
    }
}

/* The largest and the root-mean-square |a * ka - b| over the cells, in metres. */
static double worst(const float *a, double ka, const float *b, double *rms) {
  double w = 0, ss = 0;
  for (size_t c = 0; c < NX * NY; c++) {
    double d = fabs(a[c] * ka - b[c]);
    if (isnan(d)) return *rms = INFINITY;
    if (d > w) w = d;
    ss += d * d;
  }
  *rms = sqrt(ss / (NX * NY));
  return w;
}

int main(void) {
  ih_raster Tm, Tf, Tg;
  terrain(&Tm, 1, 1);
  terrain(&Tf, FOOT, FOOT);
  const double deg = 111320.0 * cos(54.0 * M_PI / 180); /* metres per degree of longitude */
  terrain(&Tg, deg, 1);
  Tg.y0 = 54.0; /* the latitude ih_method_units_of is given */
  float *Am = malloc(NX * NY * sizeof(float)), *Af = malloc(NX * NY * sizeof(float)),
        *Ag = malloc(NX * NY * sizeof(float));
  ih_error err;
  ih_method_units um = ih_method_units_of(1, 0), uf = ih_method_units_of(FOOT, 0),
                  ug = ih_method_units_of(0, 54.0);
  CHECK(um.xy_metres == 1 && um.z_metres == 1 && uf.xy_metres == FOOT && uf.z_metres == FOOT);
  CHECK(fabs(ug.xy_metres - deg) < 1e-6 * deg && ug.z_metres == 1);
  /* the conversion: vertical lengths by z's unit, horizontal ones by x's */
  ih_method_options o, c;
  ih_method_options_default(&o);
  CHECK(ih_method_options_in_units(&o, uf, &c, &err) == IH_OK);
  CHECK(fabs(c.score.interval - 5 / FOOT) < 1e-9 && fabs(c.naive.radius - 8 / FOOT) < 1e-9);
  CHECK(fabs(c.score.simplify - 0.1 / FOOT) < 1e-12 && c.score.lambda == o.score.lambda);
  CHECK(ih_method_options_in_units(&o, ug, &c, &err) == IH_OK);
  CHECK(c.score.interval == 5 && fabs(c.score.simplify - 0.1 / deg) < 1e-15);
  CHECK(ih_method_options_in_units(&o, (ih_method_units){0, 1}, &c, &err) == IH_ERR_ARG);

  ih_mosaic_options mz;
  ih_mosaic_options_default(&mz);
  mz.tile = 96;
  mz.overlap = 16;
  mz.threads = 2;
  const ih_method methods[] = {IH_METHOD_RAW, IH_METHOD_SMOOTH, IH_METHOD_NAIVE};
  for (size_t k = 0; k < sizeof methods / sizeof *methods; k++) {
    o.method = methods[k];
    o.score.interval = 1;
    CHECK(ih_method_run(&Tm, um, &o, &mz, Am, NULL, &err) == IH_OK);
    CHECK(ih_method_run(&Tf, uf, &o, &mz, Af, NULL, &err) == IH_OK);
    CHECK(ih_method_run(&Tg, ug, &o, &mz, Ag, NULL, &err) == IH_OK);
    double rf, rg, wf = worst(Af, FOOT, Am, &rf), wg = worst(Ag, 1, Am, &rg);
    /* raw and smooth: rounding alone. naive scores contours, and the Sibson coordinates
     * of the nearly cocircular sites that marching squares makes jump with the last bit
     * of a vertex, so the feet grid's rounding moves I, hence A, at a few cells: at most
     * 3 cm there, 1 mm rms (the mistakes below: 9 cm rms, 0.5 m) */
    double wmax = o.method == IH_METHOD_NAIVE ? 0.05 : 1e-4, rmax = o.method == IH_METHOD_NAIVE ? 3e-3 : 1e-4;
    CHECK_MSG(wf < wmax && rf < rmax, "%s: feet vs metres differ by %g m (rms %g)",
              ih_method_name(o.method), wf, rf);
    CHECK_MSG(wg < wmax && rg < rmax, "%s: degrees vs metres differ by %g m (rms %g)",
              ih_method_name(o.method), wg, rg);
    if (o.method != IH_METHOD_RAW) {
      /* the mistakes ih_method_run prevents, on the feet grid: smoothing with the cell size
       * in metres but z in feet (the preview did), naive with the radius and interval in
       * metres read as feet (the map did the radius): not the same */
      if (o.method == IH_METHOD_SMOOTH)
        CHECK(ih_smooth_normals(Tf.z, NX, NY, RES, &o.smooth, Af, &err) == IH_OK);
      else
        CHECK(ih_method_mosaic(&Tf, &o, &mz, Af, &err) == IH_OK);
      double rw, wrong = worst(Af, FOOT, Am, &rw);
      CHECK_MSG(rw > 5e-3 && wrong > 0.1, "%s: unconverted options differ by only %g m (rms %g)",
                ih_method_name(o.method), wrong, rw);
    }
  }
  /* one tile (no mosaic options) with stats */
  o.method = IH_METHOD_NAIVE;
  ih_method_stats st;
  CHECK(ih_method_run(&Tf, uf, &o, NULL, Af, &st, &err) == IH_OK && st.steps == o.naive.steps);
  free(Am), free(Af), free(Ag);
  ih_raster_free(&Tm), ih_raster_free(&Tf), ih_raster_free(&Tg);
  return check_summary();
}
