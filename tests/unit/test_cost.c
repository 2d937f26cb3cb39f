/* tests/unit/test_cost.c: bounded work (include/isohyp/cost.h, issue 12 items 6-7).
 *  - ih_cost_levels against the closed form: the integers k with zmin <= base + k·iv <= zmax;
 *  - the level limit: 5000 levels pass, 5001 are refused with IH_ERR_ARG and a message that
 *    states the count and the interval that would work; ih_contours_extract refuses an
 *    interval of 0.0001 on a 300² DEM of 50 m relief (494 000 levels: before, it ran past
 *    60 s and 9.5 GB) at once, without allocating the level tables;
 *  - the memory budget: a value in MiB is taken as is, 0 is half of sysconf's physical
 *    memory; bytes over the budget are refused with the estimate in the message;
 *  - the mosaic's smoothing, now in 512² blocks with the smoothing's radius as halo, gives
 *    bit for bit the whole-grid ih_smooth_normals of a 1300 x 900 DEM with nodata holes
 *    (smooth.h's promise: tiles with that overlap agree exactly). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/contour.h"
#include "isohyp/cost.h"
#include "isohyp/method.h"
#include "isohyp/parallel.h"
#include "isohyp/smooth.h"

static void terrain(ih_raster *T, size_t nx, size_t ny, double relief) {
  ih_error err = {0};
  CHECK(ih_raster_alloc(T, nx, ny, 0, (double)ny * 0.5, 0.5, 0.5, NULL, &err) == IH_OK);
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++)
      T->z[j * nx + i] = (float)(relief * (0.5 + 0.25 * sin(i / 37.0) + 0.25 * cos(j / 53.0)) +
                                 0.7 * sin(i / 3.1) * cos(j / 4.3));
}

int main(void) {
  ih_error err = {0};
  /* levels: closed form */
  CHECK(ih_cost_levels(0.5, 10, 0, 1) == 10);   /* 1..10 */
  CHECK(ih_cost_levels(0, 10, 0, 1) == 11);     /* 0..10 */
  CHECK(ih_cost_levels(0.2, 0.8, 0, 1) == 0);
  CHECK(ih_cost_levels(-7, 7, 2, 5) == 3);      /* -3, 2, 7 */
  CHECK(ih_cost_levels(10, 0, 0, 1) == 0 && ih_cost_levels(0, 10, 0, 0) == 0);
  /* the limit, at its edge */
  CHECK(ih_cost_check_levels(0, 4999, 0, 1, "m", &err) == IH_OK);   /* 5000 levels */
  CHECK(ih_cost_check_levels(0, 5000, 0, 1, "m", &err) == IH_ERR_ARG); /* 5001 */
  CHECK(strstr(err.message, "5001 contour levels") && strstr(err.message, "at most 5000"));
  CHECK(strstr(err.message, "at least 1.01 m") != NULL);
  /* the marching squares refuses before it allocates: 300² cells, 50 m of relief */
  ih_raster T;
  terrain(&T, 300, 300, 50);
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = 0.0001;
  ih_contour_set set;
  double t0 = ih_now_seconds();
  CHECK(ih_contours_extract(&T, &co, &set, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "contour levels") != NULL);
  CHECK(ih_now_seconds() - t0 < 1.0);
  co.interval = 0.1; /* 500 levels: works */
  CHECK(ih_contours_extract(&T, &co, &set, &err) == IH_OK && set.count > 0);
  ih_contour_set_free(&set);
  CHECK(ih_cost_check_raster_levels(&T, 0, 0.001, "m", &err) == IH_ERR_ARG);
  CHECK(ih_cost_check_raster_levels(&T, 0, 0.05, "m", &err) == IH_OK);
  ih_raster_free(&T);
  /* the budget */
  CHECK(ih_cost_memory_budget(100) == (size_t)100 << 20);
  double half = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE) / 2;
  CHECK(fabs((double)ih_cost_memory_budget(0) - half) < 4096);
  CHECK(ih_cost_check_bytes(99.0 * 1048576, (size_t)100 << 20, "x", "y", &err) == IH_OK);
  CHECK(ih_cost_check_bytes(300.0 * 1048576, (size_t)100 << 20, "the map", "3 cells", &err) ==
        IH_ERR_ARG);
  CHECK(strstr(err.message, "the map needs about 300.0 MiB (3 cells)") &&
        strstr(err.message, "budget of 100 MiB"));
  /* the smoothing in blocks equals the whole grid, with holes */
  terrain(&T, 1300, 900, 40);
  for (size_t j = 400; j < 470; j++)
    for (size_t i = 500; i < 530; i++) T.z[j * T.nx + i] = NAN;
  for (size_t i = 0; i < T.nx; i++) T.z[200 * T.nx + i] = NAN; /* a row across blocks */
  ih_method_options mo;
  ih_method_options_default(&mo);
  mo.method = IH_METHOD_SMOOTH;
  ih_mosaic_options mz;
  ih_mosaic_options_default(&mz);
  mz.threads = 2;
  float *A = malloc(T.nx * T.ny * sizeof *A), *W = malloc(T.nx * T.ny * sizeof *W);
  CHECK(A && W);
  CHECK(ih_method_mosaic(&T, &mo, &mz, A, &err) == IH_OK);
  CHECK(ih_smooth_normals(T.z, T.nx, T.ny, T.dx, &mo.smooth, W, &err) == IH_OK);
  size_t differ = 0;
  for (size_t c = 0; c < T.nx * T.ny; c++)
    if (memcmp(&A[c], &W[c], sizeof(float)) && !(isnan(A[c]) && isnan(W[c]))) differ++;
  CHECK_MSG(differ == 0, "%zu cells differ from the whole-grid smoothing", differ);
  free(A);
  free(W);
  ih_raster_free(&T);
  return check_summary();
}
