/* src/pipeline/cost.c: cost estimates and limits of a request (include/isohyp/cost.h):
 * contour levels in a height range, and bytes against the memory budget. */
#define _DEFAULT_SOURCE
#include "isohyp/cost.h"

#include <math.h>
#include <unistd.h>

double ih_cost_levels(double zmin, double zmax, double base, double interval) {
  if (!(interval > 0) || !(zmin <= zmax) || !isfinite(zmin) || !isfinite(zmax)) return 0;
  double kmin = ceil((zmin - base) / interval), kmax = floor((zmax - base) / interval);
  return kmax >= kmin ? kmax - kmin + 1 : 0;
}

int ih_cost_height_range(const ih_raster *r, double *zmin, double *zmax) {
  double lo = INFINITY, hi = -INFINITY;
  for (size_t n = r->nx * r->ny, q = 0; q < n; q++) {
    float v = r->z[q];
    if (ih_raster_missing(r, v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  *zmin = lo;
  *zmax = hi;
  return lo <= hi;
}

ih_status ih_cost_check_levels(double zmin, double zmax, double base, double interval,
                               const char *unit, ih_error *err) {
  double n = ih_cost_levels(zmin, zmax, base, interval);
  if (n <= IH_COST_MAX_LEVELS) return IH_OK;
  /* the finest interval that stays within the limit, rounded up to 3 significant digits */
  double need = (zmax - zmin) / (IH_COST_MAX_LEVELS - 1);
  double mag = pow(10, floor(log10(need)) - 2);
  need = ceil(need / mag) * mag;
  if (!unit) unit = "";
  const char *sp = *unit ? " " : "";
  return ih_fail(err, IH_ERR_ARG,
                 "interval %g%s%s gives %.0f contour levels over the heights %.6g..%.6g%s%s (at "
                 "most %d): choose an interval of at least %.3g%s%s",
                 interval, sp, unit, n, zmin, zmax, sp, unit, IH_COST_MAX_LEVELS, need, sp, unit);
}

ih_status ih_cost_check_raster_levels(const ih_raster *r, double base, double interval,
                                      const char *unit, ih_error *err) {
  double lo, hi;
  if (!ih_cost_height_range(r, &lo, &hi)) return IH_OK;
  return ih_cost_check_levels(lo, hi, base, interval, unit, err);
}

size_t ih_cost_memory_budget(double memory_mib) {
  if (memory_mib > 0) return (size_t)(memory_mib * 1048576.0);
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return (size_t)1 << 30;
  return (size_t)((double)pages * (double)page / 2);
}

ih_status ih_cost_check_bytes(double bytes, size_t budget, const char *what,
                              const char *detail, ih_error *err) {
  if (bytes <= (double)budget) return IH_OK;
  return ih_fail(err, IH_ERR_ARG,
                 "%s needs about %.1f MiB (%s), over the memory budget of %.0f MiB (--memory): "
                 "make the area smaller (--polygon), the cells larger (--res) or raise --memory",
                 what, bytes / 1048576.0, detail ? detail : "", (double)budget / 1048576.0);
}
