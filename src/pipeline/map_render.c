/* src/pipeline/map_render.c: the PNG preview of `isohyp map --png`. cairo draws on an
 * image surface sized from the DEM's extent at the map scale and dpi; features are
 * drawn as ISOM 2017-2 shows them (brown 101/102/103, 0.14/0.25 mm lines at 1:15000,
 * dots 109 of 0.75 mm, 110 ellipses, 111 U-depressions, 101.1 ticks), Bézier segments
 * as cubic curves. The hillshade is Horn's slope/aspect shading, sun at 315°/45°. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <cairo.h>

#include "pipeline/map_render.h"
#include "base/ih_base.h"
#include "base/output_set.h"

typedef struct view {
  double x0, y0;   /* ground of the picture's top-left corner */
  double px_per_m; /* picture pixels per ground unit */
  double mm;       /* pixels per paper millimetre */
  double enlarge;  /* 1.5 at 1:10000 */
} view;

static void to_px(const view *v, double x, double y, double *px, double *py) {
  *px = (x - v->x0) * v->px_per_m;
  *py = (v->y0 - y) * v->px_per_m;
}

static void path_of(cairo_t *c, const view *v, const ih_carto_feature *f) {
  double px, py;
  to_px(v, f->v[0].x, f->v[0].y, &px, &py);
  cairo_move_to(c, px, py);
  for (size_t k = 0; k + 1 < f->n;) {
    if ((f->v[k].flags & 1u) && k + 3 < f->n) {
      double ax, ay, bx, by, ex, ey;
      to_px(v, f->v[k + 1].x, f->v[k + 1].y, &ax, &ay);
      to_px(v, f->v[k + 2].x, f->v[k + 2].y, &bx, &by);
      to_px(v, f->v[k + 3].x, f->v[k + 3].y, &ex, &ey);
      cairo_curve_to(c, ax, ay, bx, by, ex, ey);
      k += 3;
    } else {
      to_px(v, f->v[k + 1].x, f->v[k + 1].y, &px, &py);
      cairo_line_to(c, px, py);
      k++;
    }
  }
  if (f->geom == IH_CARTO_RING) cairo_close_path(c);
}

static void hillshade(cairo_surface_t *s, const view *v, const ih_raster *dem) {
  unsigned char *data = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s), W = cairo_image_surface_get_width(s),
      H = cairo_image_surface_get_height(s);
  const double az = 315 * IH_PI / 180, alt = 45 * IH_PI / 180;
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) {
      double gx = v->x0 + (x + 0.5) / v->px_per_m, gy = v->y0 - (y + 0.5) / v->px_per_m;
      long i = (long)floor((gx - dem->x0) / dem->dx), j = (long)floor((dem->y0 - gy) / dem->dy);
      double shade = 1.0;
      if (i >= 1 && j >= 1 && i + 1 < (long)dem->nx && j + 1 < (long)dem->ny) {
        const float *z = dem->z;
        size_t nx = dem->nx;
#define Z(a, b) z[(size_t)(j + (b)) * nx + (size_t)(i + (a))]
        double a = Z(-1, -1), b = Z(0, -1), cc = Z(1, -1), d = Z(-1, 0), f = Z(1, 0), g = Z(-1, 1),
               h = Z(0, 1), k = Z(1, 1);
#undef Z
        if (!isnan(a + b + cc + d + f + g + h + k)) {
          double dzdx = ((cc + 2 * f + k) - (a + 2 * d + g)) / (8 * dem->dx);
          double dzdy = ((g + 2 * h + k) - (a + 2 * b + cc)) / (8 * dem->dy);
          double slope = atan(hypot(dzdx, dzdy)), aspect = atan2(dzdy, -dzdx);
          double l = sin(alt) * cos(slope) + cos(alt) * sin(slope) * cos(az - IH_PI / 2 - aspect);
          shade = 0.55 + 0.45 * (l < 0 ? 0 : l);
        }
      }
      unsigned char g8 = (unsigned char)(255 * shade);
      uint32_t *p = (uint32_t *)(data + y * stride) + x;
      *p = 0xFF000000u | ((uint32_t)g8 << 16) | ((uint32_t)g8 << 8) | g8;
    }
  cairo_surface_mark_dirty(s);
}

ih_status ih__mapmaker_render_png(const char *path, const ih_raster *dem, const ih_carto_set *cs,
                                  unsigned scale, double dpi, int shade, ih_error *err) {
  view v = {.x0 = dem->x0, .y0 = dem->y0, .mm = dpi / 25.4, .enlarge = scale == 10000 ? 1.5 : 1.0};
  v.px_per_m = v.mm * 1000.0 / scale; /* 1 ground metre = 1000/scale paper mm */
  double W = dem->nx * dem->dx * v.px_per_m, H = dem->ny * dem->dy * v.px_per_m;
  if (W < 1 || H < 1 || W * H > 4e8)
    return ih_fail(err, IH_ERR_ARG, "%s: a %.0f x %.0f pixel preview is out of range: change --dpi", path, W, H);
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)ceil(W), (int)ceil(H));
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return ih_fail(err, IH_ERR_NOMEM, "%s: cannot make a %.0f x %.0f picture", path, W, H);
  }
  cairo_t *c = cairo_create(s);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  if (shade) hillshade(s, &v, dem);
  const double brown[3] = {209 / 255.0, 92 / 255.0, 0};
  cairo_set_source_rgb(c, brown[0], brown[1], brown[2]);
  cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
  cairo_set_line_join(c, CAIRO_LINE_JOIN_ROUND);
  const double mm = v.mm * v.enlarge;
  for (size_t k = 0; k < cs->count; k++) {
    const ih_carto_feature *f = &cs->features[k];
    double px, py;
    if (f->geom == IH_CARTO_POINT) {
      to_px(&v, f->v[0].x, f->v[0].y, &px, &py);
      cairo_save(c);
      cairo_translate(c, px, py);
      if (!strcmp(f->code, "110") || !strcmp(f->code, "101.1"))
        cairo_rotate(c, -(f->angle - IH_PI / 2)); /* the symbol's up axis along angle */
      if (!strcmp(f->code, "109")) {
        cairo_arc(c, 0, 0, 0.375 * mm, 0, 2 * IH_PI);
        cairo_fill(c);
      } else if (!strcmp(f->code, "110")) {
        cairo_save(c);
        cairo_scale(c, 0.35 * mm, 0.6 * mm);
        cairo_arc(c, 0, 0, 1, 0, 2 * IH_PI);
        cairo_restore(c);
        cairo_fill(c);
      } else if (!strcmp(f->code, "111")) {
        cairo_set_line_width(c, 0.18 * mm);
        cairo_arc_negative(c, 0, -0.1 * mm, 0.4 * mm, IH_PI, 0);
        cairo_stroke(c);
      } else if (!strcmp(f->code, "101.1")) {
        cairo_set_line_width(c, 0.14 * mm);
        cairo_move_to(c, 0, 0);
        cairo_line_to(c, 0, -0.5 * mm);
        cairo_stroke(c);
      }
      cairo_restore(c);
      continue;
    }
    double w = !strcmp(f->code, "102") ? 0.25 : 0.14;
    cairo_set_line_width(c, w * mm);
    if (!strcmp(f->code, "103")) {
      double dash[2] = {2.5 * mm, 0.25 * mm};
      cairo_set_dash(c, dash, 2, 0);
    } else {
      cairo_set_dash(c, NULL, 0, 0);
    }
    path_of(c, &v, f);
    cairo_stroke(c);
  }
  cairo_destroy(c);
  ih__temp_file tf;
  ih_status st = ih__temp_file_begin(&tf, path, err);
  if (st) {
    cairo_surface_destroy(s);
    return st;
  }
  cairo_status_t cs_st = cairo_surface_write_to_png(s, tf.path);
  cairo_surface_destroy(s);
  if (cs_st != CAIRO_STATUS_SUCCESS) {
    ih__temp_file_discard(&tf);
    return ih_fail(err, IH_ERR_IO, "%s: writing the PNG failed: %s", path, cairo_status_to_string(cs_st));
  }
  return ih__temp_file_commit(&tf, err);
}
