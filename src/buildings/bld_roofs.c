/* src/buildings/bld_roofs.c: roofs found without a building class (issue 13 item 5: "flat
 * roofs of single returns more than 2 m above ground where the file has no class 6"), the
 * grid that the building stage (bld_run.c) closes, traces and squares as it does class 6.
 *
 * A return is a roof candidate when it is a single return (return 1 of 1: the pulse met
 * one hard surface) at least roof_height above the DEM (ih_raster_bilinear), and not
 * classified ground (2), low/medium/high vegetation (3/4/5), noise (7, 18) or water (9)
 * (class 6 counts as unclassified: --building-source roofs on a classified file compares
 * the roofs with the producer's buildings);
 * every return that high counts towards the share of single returns. Each grid cell keeps
 * the moments of its candidates (count, sums of x, y, h and their products, about the
 * cell's centre and its first candidate's height: floats stay exact enough).
 *
 * A 3 x 3 window of cells is a roof when its candidates
 *   - are at least 6, spread over it (a variance of x and of y of at least 0.15 m², a fifth
 *     of a full 3-cell window's 0.75: not one row of cells at a wall),
 *   - are at least roof_single of the returns above roof_height in it (a roof stops the
 *     pulse; a crown splits it into first, intermediate and last returns), and
 *   - lie on a plane within roof_rms: the least-squares plane h = a + b x + c y of the
 *     window (the normal equations in the centred moments), and the root mean square of
 *     its residuals. A flat or pitched
 *     roof face is a plane to the survey's noise; a crown's surface bulges and breaks by
 *     decimetres to metres over 3 m, and a 3-cell window straddling a roof ridge is
 *     bridged by the closing in bld_run.c.
 * Every cell with candidates in a roof window is a roof cell. Memory: 44 bytes a cell.
 * Written here: the test is a few moments a cell, and no library in isohyp's dependencies
 * (GDAL, GEOS, PROJ) segments point clouds. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bld_internal.h"
#include "isohyp/raster.h"

typedef struct cell_acc {
  float ref;                               /* first candidate's height (m) */
  float sx, sy, sh, sxx, sxy, syy, sxh, syh, shh; /* about the centre and ref (m) */
  uint16_t n;                              /* candidates */
  uint16_t high;                           /* all returns above roof_height */
} cell_acc;

struct ih__bld_roofs {
  const ih_raster *dem;
  size_t nx, ny;
  double x0, y0, cell, u2m, height, rms, single;
  cell_acc *c;
};

ih__bld_roofs *ih__bld_roofs_new(const ih_raster *dem, size_t nx, size_t ny, double x0, double y0,
                                 double cell, double unit_to_metre, const ih_bld_options *o) {
  ih__bld_roofs *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->c = calloc(nx * ny, sizeof *r->c);
  if (!r->c) {
    free(r);
    return NULL;
  }
  r->dem = dem;
  r->nx = nx;
  r->ny = ny;
  r->x0 = x0;
  r->y0 = y0;
  r->cell = cell;
  r->u2m = unit_to_metre > 0 ? unit_to_metre : 1;
  r->height = o->roof_height;
  r->rms = o->roof_rms;
  r->single = o->roof_single;
  return r;
}

void ih__bld_roofs_free(ih__bld_roofs *r) {
  if (!r) return;
  free(r->c);
  free(r);
}

void ih__bld_roofs_add(ih__bld_roofs *r, const ih_point *p) {
  int cls = p->classification;
  if ((p->flags & 4u) || cls == 2 || cls == 7 || cls == 18 || cls == 9) return;
  double fx = (p->x - r->x0) / r->cell, fy = (r->y0 - p->y) / r->cell;
  if (!(fx >= 0 && fy >= 0 && fx < (double)r->nx && fy < (double)r->ny)) return;
  double zg = ih_raster_bilinear(r->dem, p->x, p->y);
  if (isnan(zg)) return;
  double h = (p->z - zg) * r->u2m;
  if (!(h >= r->height)) return;
  size_t i = (size_t)fx, j = (size_t)fy;
  cell_acc *a = &r->c[j * r->nx + i];
  if (a->high < UINT16_MAX) a->high++;
  if (p->return_number > 1 || p->number_of_returns > 1 || (cls >= 3 && cls <= 5)) return;
  if (a->n == UINT16_MAX) return;
  float x = (float)((fx - (double)i - 0.5) * r->cell * r->u2m);
  float y = (float)(((double)j + 0.5 - fy) * r->cell * r->u2m);
  if (!a->n) a->ref = (float)h;
  float d = (float)(h - a->ref);
  a->n++;
  a->sx += x;
  a->sy += y;
  a->sh += d;
  a->sxx += x * x;
  a->sxy += x * y;
  a->syy += y * y;
  a->sxh += x * d;
  a->syh += y * d;
  a->shh += d * d;
}

/* Whether the 3 x 3 window centred on cell (i, j) is a roof (the header's rules). */
static int roof_window(const ih__bld_roofs *r, size_t i, size_t j) {
  const cell_acc *c0 = &r->c[j * r->nx + i];
  if (!c0->n) return 0;
  const double cm = r->cell * r->u2m, R = c0->ref;
  double N = 0, H = 0, X = 0, Y = 0, Hs = 0, XX = 0, XY = 0, YY = 0, XH = 0, YH = 0, HH = 0;
  for (int dj = -1; dj <= 1; dj++)
    for (int di = -1; di <= 1; di++) {
      long a = (long)i + di, b = (long)j + dj;
      if (a < 0 || b < 0 || a >= (long)r->nx || b >= (long)r->ny) continue;
      const cell_acc *c = &r->c[(size_t)b * r->nx + (size_t)a];
      H += c->high;
      if (!c->n) continue;
      double n = c->n, ox = di * cm, oy = -dj * cm, dr = c->ref - R;
      N += n;
      X += c->sx + n * ox;
      Y += c->sy + n * oy;
      Hs += c->sh + n * dr;
      XX += c->sxx + 2 * ox * c->sx + n * ox * ox;
      YY += c->syy + 2 * oy * c->sy + n * oy * oy;
      XY += c->sxy + ox * c->sy + oy * c->sx + n * ox * oy;
      XH += c->sxh + ox * c->sh + dr * c->sx + n * ox * dr;
      YH += c->syh + oy * c->sh + dr * c->sy + n * oy * dr;
      HH += c->shh + 2 * dr * c->sh + n * dr * dr;
    }
  if (N < 6 || N < r->single * H) return 0;
  double mx = X / N, my = Y / N, mh = Hs / N;
  double cxx = XX / N - mx * mx, cyy = YY / N - my * my, cxy = XY / N - mx * my;
  double cxh = XH / N - mx * mh, cyh = YH / N - my * mh, chh = HH / N - mh * mh;
  if (cxx < 0.15 || cyy < 0.15) return 0;
  double det = cxx * cyy - cxy * cxy;
  if (!(det > 1e-6)) return 0;
  double bx = (cyy * cxh - cxy * cyh) / det, by = (cxx * cyh - cxy * cxh) / det;
  double mse = chh - bx * cxh - by * cyh;
  return mse <= r->rms * r->rms;
}

size_t ih__bld_roofs_mark(const ih__bld_roofs *r, uint8_t *g) {
  for (size_t j = 0; j < r->ny; j++)
    for (size_t i = 0; i < r->nx; i++) {
      if (!roof_window(r, i, j)) continue;
      for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++) {
          long a = (long)i + di, b = (long)j + dj;
          if (a < 0 || b < 0 || a >= (long)r->nx || b >= (long)r->ny) continue;
          size_t k = (size_t)b * r->nx + (size_t)a;
          if (r->c[k].n) g[k] = 1;
        }
    }
  size_t on = 0;
  for (size_t k = 0; k < r->nx * r->ny; k++)
    if (g[k]) on += r->c[k].n;
  return on;
}
