/* src/pipeline/map_render.c: the picture of `isohyp map --png` (src/pipeline/map_render.h).
 * cairo draws every object of the map (the ih_map that the .omap is written from) on an
 * image surface sized from the extent of the DEM's cells with a height at the map scale
 * and dpi, ink by ink in
 * ISOM 2017-2's colour order (src/map/isom_style.h: yellows, greens, white, blue areas,
 * brown, blue, black; within an ink, in the map's object order), each symbol as the style
 * table src/map/isom_style.c says: area fills with holes (even-odd), stripes and dot
 * grids clipped to their area and turned to magnetic north, lines with their dashes,
 * cliff tags on the right of the drawing direction (the downhill side), point symbols
 * at their direction. Bezier segments are cubic curves. The hillshade is Horn's
 * slope/aspect shading, sun at 315 deg / 45 deg, multiplied over the area inks.
 * The PNG gets a pHYs chunk with its dpi (PNG 1.2, section 4.2.4.2: pixels per metre),
 * which cairo does not write, so that it prints at the map scale.
 * Written here: no library draws ISOM symbols; cairo does the rasterising. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cairo.h>

#include "pipeline/map_render.h"
#include "base/ih_base.h"
#include "base/output_set.h"
#include "map/isom_style.h"

typedef struct view {
  double x0, y0;   /* ground of the picture's top-left corner */
  double px_per_u; /* picture pixels per ground unit */
  double mm;       /* pixels per paper millimetre of the symbols (x ih__isom_symbol_factor) */
  double griv;     /* radians: magnetic north, clockwise from the picture's up */
  int w, h;
} view;

static void to_px(const view *v, double x, double y, double *px, double *py) {
  *px = (x - v->x0) * v->px_per_u;
  *py = (v->y0 - y) * v->px_per_u;
}

/* The object's path: subpaths end at PART_END vertices; rings are closed. */
static void object_path(cairo_t *c, const view *v, const ih_map_object *o) {
  const ih_map_vertex *p = o->vertices;
  size_t n = o->nvertices;
  double px, py, ax, ay, bx, by;
  cairo_new_path(c);
  if (!n) return;
  to_px(v, p[0].x, p[0].y, &px, &py);
  cairo_move_to(c, px, py);
  for (size_t k = 0; k < n;) {
    if (p[k].flags & IH_MAP_PART_END) {
      if (o->geometry == IH_MAP_RING) cairo_close_path(c);
      if (++k < n) {
        to_px(v, p[k].x, p[k].y, &px, &py);
        cairo_move_to(c, px, py);
      }
      continue;
    }
    if (k + 1 >= n) break;
    if ((p[k].flags & IH_MAP_CURVE_START) && k + 3 < n) {
      to_px(v, p[k + 1].x, p[k + 1].y, &ax, &ay);
      to_px(v, p[k + 2].x, p[k + 2].y, &bx, &by);
      to_px(v, p[k + 3].x, p[k + 3].y, &px, &py);
      cairo_curve_to(c, ax, ay, bx, by, px, py);
      k += 3;
    } else {
      to_px(v, p[k + 1].x, p[k + 1].y, &px, &py);
      cairo_line_to(c, px, py);
      k++;
    }
  }
}

/* The bounding box of the object in pixels. */
static void object_box(const view *v, const ih_map_object *o, double b[4]) {
  b[0] = b[1] = INFINITY;
  b[2] = b[3] = -INFINITY;
  for (size_t k = 0; k < o->nvertices; k++) {
    double px, py;
    to_px(v, o->vertices[k].x, o->vertices[k].y, &px, &py);
    if (px < b[0]) b[0] = px;
    if (py < b[1]) b[1] = py;
    if (px > b[2]) b[2] = px;
    if (py > b[3]) b[3] = py;
  }
}

/* A pattern over the area: lines along (or a grid turned from) magnetic north, anchored
 * at the picture's corner so that neighbouring areas continue it. */
static void area_pattern(cairo_t *c, const view *v, const ih_map_object *o, const ih_isom_part *pt) {
  double b[4];
  object_box(v, o, b);
  if (b[2] < 0 || b[3] < 0 || b[0] > v->w || b[1] > v->h) return;
  cairo_save(c);
  object_path(c, v, o);
  cairo_set_fill_rule(c, CAIRO_FILL_RULE_EVEN_ODD);
  cairo_clip(c);
  double sp = pt->spacing * v->mm;
  double turn = v->griv + ih__isom_pattern_turn_deg(pt->kind) * IH_PI / 180;
  double cs = cos(turn), sn = sin(turn);
  double cx = 0.5 * (b[0] + b[2]), cy = 0.5 * (b[1] + b[3]);
  double r = 0.5 * hypot(b[2] - b[0], b[3] - b[1]) + sp;
  /* the box's centre in the turned frame (device = R(turn) user) */
  double ux = cx * cs + cy * sn, uy = -cx * sn + cy * cs;
  cairo_rotate(c, turn);
  long i0 = (long)floor((ux - r) / sp), i1 = (long)ceil((ux + r) / sp);
  if (pt->kind == IH_PART_STRIPES) {
    cairo_set_line_width(c, pt->width * v->mm);
    cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
    for (long i = i0; i <= i1; i++) {
      cairo_move_to(c, i * sp, uy - r);
      cairo_line_to(c, i * sp, uy + r);
    }
    cairo_stroke(c);
  } else {
    long j0 = (long)floor((uy - r) / sp), j1 = (long)ceil((uy + r) / sp);
    double rad = 0.5 * pt->size * v->mm;
    for (long i = i0; i <= i1; i++)
      for (long j = j0; j <= j1; j++) {
        cairo_new_sub_path(c);
        cairo_arc(c, i * sp, j * sp, rad, 0, 2 * IH_PI);
      }
    cairo_fill(c);
  }
  cairo_restore(c);
}

/* Tags along each part of a line, on the right of the drawing direction: one at each end
 * (inside the line by half a tag's width) and evenly spaced about pt->spacing between. */
static void line_tags(cairo_t *c, const view *v, const ih_map_object *o, const ih_isom_part *pt) {
  object_path(c, v, o);
  cairo_path_t *path = cairo_copy_path_flat(c);
  cairo_new_path(c);
  if (!path || path->status != CAIRO_STATUS_SUCCESS) {
    cairo_path_destroy(path);
    return;
  }
  const double tw = pt->width * v->mm, reach = (0.5 * pt->line_width + pt->size) * v->mm;
  const double sp = pt->spacing * v->mm;
  /* the flattened parts as point lists */
  size_t cap = (size_t)path->num_data, np = 0;
  double *xy = malloc(2 * (cap + 1) * sizeof *xy);
  if (!xy) {
    cairo_path_destroy(path);
    return;
  }
  cairo_set_line_width(c, tw);
  cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
  for (int i = 0; i <= path->num_data; i += i < path->num_data ? path->data[i].header.length : 1) {
    int end = i == path->num_data || path->data[i].header.type == CAIRO_PATH_MOVE_TO;
    if (end && np >= 2) {
      double L = 0;
      for (size_t k = 1; k < np; k++) L += hypot(xy[2 * k] - xy[2 * k - 2], xy[2 * k + 1] - xy[2 * k - 1]);
      long n = L > tw ? lround((L - tw) / sp) : 0;
      if (n < 1) n = 1;
      size_t seg = 1;
      double at = 0; /* length at the start of segment seg */
      for (long t = 0; t <= n; t++) {
        double s = L > tw ? 0.5 * tw + t * (L - tw) / n : 0.5 * L;
        double dx = 0, dy = 0, l = 0;
        while (seg < np) {
          dx = xy[2 * seg] - xy[2 * seg - 2];
          dy = xy[2 * seg + 1] - xy[2 * seg - 1];
          l = hypot(dx, dy);
          if (at + l >= s - 1e-9 || seg + 1 == np) break;
          at += l;
          seg++;
        }
        if (!(l > 0)) continue;
        double f = (s - at) / l;
        double px = xy[2 * seg - 2] + f * dx, py = xy[2 * seg - 1] + f * dy;
        /* right of the drawing direction, in a y-down picture */
        double nx = -dy / l, ny = dx / l;
        cairo_move_to(c, px, py);
        cairo_line_to(c, px + reach * nx, py + reach * ny);
      }
      cairo_stroke(c);
    }
    if (end) np = 0;
    if (i == path->num_data) break;
    const cairo_path_data_t *d = &path->data[i];
    if (d->header.type == CAIRO_PATH_MOVE_TO || d->header.type == CAIRO_PATH_LINE_TO) {
      xy[2 * np] = d[1].point.x;
      xy[2 * np + 1] = d[1].point.y;
      np++;
    } else if (d->header.type == CAIRO_PATH_CLOSE_PATH && np >= 1) {
      xy[2 * np] = xy[0];
      xy[2 * np + 1] = xy[1];
      np++;
    }
  }
  free(xy);
  cairo_path_destroy(path);
}

static void point_part(cairo_t *c, const view *v, const ih_map_object *o, const ih_isom_part *pt) {
  double px, py, mm = v->mm;
  to_px(v, o->vertices[0].x, o->vertices[0].y, &px, &py);
  if (px < -50 * mm || py < -50 * mm || px > v->w + 50 * mm || py > v->h + 50 * mm) return;
  cairo_save(c);
  cairo_translate(c, px, py);
  /* rotatable symbols turn their up axis to the object's direction (radians from grid
   * east, counter-clockwise); upright ones stand to magnetic north */
  if (pt->kind == IH_PART_ELLIPSE || pt->kind == IH_PART_SLOPE)
    cairo_rotate(c, -(o->angle - IH_PI / 2));
  else
    cairo_rotate(c, v->griv);
  cairo_new_path(c);
  switch (pt->kind) {
    case IH_PART_DOT:
      cairo_arc(c, 0, 0, 0.5 * pt->size * mm, 0, 2 * IH_PI);
      cairo_fill(c);
      break;
    case IH_PART_ELLIPSE:
      cairo_save(c);
      cairo_scale(c, 0.5 * pt->size * mm, 0.5 * pt->size2 * mm);
      cairo_arc(c, 0, 0, 1, 0, 2 * IH_PI);
      cairo_restore(c);
      cairo_fill(c);
      break;
    case IH_PART_U: { /* the inked half annulus's centroid at the origin (src/map/isom.c) */
      double w = pt->width, r = (pt->size - w) / 2, ro = r + w / 2, ri = r - w / 2;
      double yc = -4 * (ro * ro * ro - ri * ri * ri) / (3 * IH_PI * (ro * ro - ri * ri));
      cairo_set_line_width(c, w * mm);
      cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
      cairo_arc(c, 0, yc * mm, r * mm, 0, IH_PI);
      cairo_stroke(c);
      break;
    }
    case IH_PART_V: { /* the stroked V's centroid at the origin (src/map/isom.c) */
      double w = pt->width, hw = pt->size / 2, hgt = pt->size2;
      double len = sqrt(hw * hw + hgt * hgt), xi = hw - w * len / hgt, yi = hgt * xi / hw;
      double a1 = hw * hgt, a2 = xi * yi, cyv = (a1 * hgt / 3 - a2 * yi / 3) / (a1 - a2);
      const double P[6][2] = {{xi, -cyv}, {hw, -cyv}, {0, hgt - cyv}, {-hw, -cyv}, {-xi, -cyv}, {0, yi - cyv}};
      cairo_move_to(c, P[0][0] * mm, P[0][1] * mm);
      for (int k = 1; k < 6; k++) cairo_line_to(c, P[k][0] * mm, P[k][1] * mm);
      cairo_close_path(c);
      cairo_fill(c);
      break;
    }
    case IH_PART_SLOPE:
      cairo_set_line_width(c, pt->width * mm);
      cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
      cairo_move_to(c, 0, 0);
      cairo_line_to(c, 0, -pt->size * mm);
      cairo_stroke(c);
      break;
    default: break;
  }
  cairo_restore(c);
}

static void draw_part(cairo_t *c, const view *v, const ih_map_object *o, const ih_isom_part *pt) {
  if (o->geometry == IH_MAP_POINT) {
    point_part(c, v, o, pt);
    return;
  }
  switch (pt->kind) {
    case IH_PART_FILL:
      if (o->geometry != IH_MAP_RING) return;
      object_path(c, v, o);
      cairo_set_fill_rule(c, CAIRO_FILL_RULE_EVEN_ODD);
      cairo_fill(c);
      break;
    case IH_PART_LINE:
      object_path(c, v, o);
      cairo_set_line_width(c, pt->width * v->mm);
      if (pt->dash > 0) {
        double dash[2] = {pt->dash * v->mm, pt->gap * v->mm};
        cairo_set_dash(c, dash, 2, 0);
        cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
      } else {
        cairo_set_dash(c, NULL, 0, 0);
        cairo_set_line_cap(c, CAIRO_LINE_CAP_ROUND);
      }
      cairo_stroke(c);
      cairo_set_dash(c, NULL, 0, 0);
      break;
    case IH_PART_STRIPES:
    case IH_PART_DOTS:
      if (o->geometry == IH_MAP_RING) area_pattern(c, v, o, pt);
      break;
    case IH_PART_TAGS: line_tags(c, v, o, pt); break;
    default: break;
  }
}

/* A hillshade of the DEM as grey levels (0.55..1) on a surface of the picture's size. */
static cairo_surface_t *hillshade(const view *v, const ih_raster *dem) {
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, v->w, v->h);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return NULL;
  }
  cairo_surface_flush(s);
  unsigned char *data = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s);
  const double az = 315 * IH_PI / 180, alt = 45 * IH_PI / 180;
  for (int y = 0; y < v->h; y++)
    for (int x = 0; x < v->w; x++) {
      double gx = v->x0 + (x + 0.5) / v->px_per_u, gy = v->y0 - (y + 0.5) / v->px_per_u;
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
  return s;
}

ih_status ih__mapmaker_png_size(const char *what, double width_m, double height_m,
                                unsigned scale, double dpi, int shade, size_t budget,
                                int *w, int *h, double *bytes, ih_error *err) {
  /* paper inches = ground metres x 1000 / scale / 25.4 */
  double W = ceil(width_m * 1000.0 / scale / 25.4 * dpi - 1e-6);
  double H = ceil(height_m * 1000.0 / scale / 25.4 * dpi - 1e-6);
  double need = (isfinite(W) && isfinite(H) ? W * H : INFINITY) * (shade ? 8.0 : 4.0);
  if (bytes) *bytes = need;
  if (!(W >= 1 && H >= 1) || W > 32767 || H > 32767)
    return ih_fail(err, IH_ERR_ARG,
                   "%s: a %.0f x %.0f pixel picture (%g dpi at 1:%u over %.0f m x %.0f m) is out of "
                   "range (1..32767 pixels a side): lower --dpi or make the area smaller",
                   what, W, H, dpi, scale, width_m, height_m);
  if (need > (double)budget)
    return ih_fail(err, IH_ERR_ARG,
                   "%s: a %.0f x %.0f pixel picture (%g dpi at 1:%u over %.0f m x %.0f m) needs "
                   "about %.0f MiB, over the %.0f MiB of the memory budget it may use: lower --dpi, "
                   "make the area smaller or raise --memory",
                   what, W, H, dpi, scale, width_m, height_m, need / 1048576.0, budget / 1048576.0);
  *w = (int)W;
  *h = (int)H;
  return IH_OK;
}

/* ---- the PNG, with a pHYs chunk after IHDR --------------------------------------- */

typedef struct membuf {
  unsigned char *d;
  size_t n, cap;
} membuf;

static cairo_status_t to_mem(void *user, const unsigned char *data, unsigned int len) {
  membuf *b = user;
  if (b->n + len > b->cap) {
    size_t cap = b->cap ? b->cap : 65536;
    while (cap < b->n + len) cap *= 2;
    unsigned char *nd = realloc(b->d, cap);
    if (!nd) return CAIRO_STATUS_NO_MEMORY;
    b->d = nd;
    b->cap = cap;
  }
  memcpy(b->d + b->n, data, len);
  b->n += len;
  return CAIRO_STATUS_SUCCESS;
}

static uint32_t crc32_png(const unsigned char *p, size_t n) { /* PNG 1.2, annex D */
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; i++) {
    c ^= p[i];
    for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

static void be32(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24);
  p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8);
  p[3] = (unsigned char)v;
}

static ih_status write_png(const char *path, cairo_surface_t *s, double dpi, ih_error *err) {
  membuf b = {0};
  cairo_status_t cst = cairo_surface_write_to_png_stream(s, to_mem, &b);
  if (cst != CAIRO_STATUS_SUCCESS || b.n < 33) {
    free(b.d);
    return ih_fail(err, IH_ERR_IO, "%s: encoding the PNG failed: %s", path, cairo_status_to_string(cst));
  }
  unsigned char phys[21];
  uint32_t ppm = (uint32_t)lround(dpi / 0.0254);
  be32(phys, 9);
  memcpy(phys + 4, "pHYs", 4);
  be32(phys + 8, ppm);
  be32(phys + 12, ppm);
  phys[16] = 1; /* the unit is the metre */
  be32(phys + 17, crc32_png(phys + 4, 13));
  ih__temp_file tf;
  ih_status st = ih__temp_file_begin(&tf, path, err);
  if (st) {
    free(b.d);
    return st;
  }
  FILE *f = fopen(tf.path, "wb");
  int ok = f && fwrite(b.d, 1, 33, f) == 33 && fwrite(phys, 1, sizeof phys, f) == sizeof phys &&
           fwrite(b.d + 33, 1, b.n - 33, f) == b.n - 33;
  if (f && fclose(f) != 0) ok = 0;
  free(b.d);
  if (!ok) {
    ih__temp_file_discard(&tf);
    return ih_fail(err, IH_ERR_IO, "%s: writing the PNG failed", path);
  }
  return ih__temp_file_commit(&tf, err);
}

ih_status ih__mapmaker_render_png(const char *path, const ih_raster *dem, double u2m,
                                  const ih_map *map, unsigned scale, double dpi,
                                  double grivation_deg, int shade, size_t budget, ih_error *err) {
  if (!(u2m > 0)) u2m = 1;
  /* the picture covers the DEM's cells that hold a height (the tiles beyond the data are
   * left out) */
  size_t i0 = dem->nx, i1 = 0, j0 = dem->ny, j1 = 0;
  for (size_t j = 0; j < dem->ny; j++)
    for (size_t i = 0; i < dem->nx; i++)
      if (!isnan(dem->z[j * dem->nx + i])) {
        if (i < i0) i0 = i;
        if (i > i1) i1 = i;
        if (j < j0) j0 = j;
        if (j > j1) j1 = j;
      }
  if (i0 > i1 || j0 > j1) {
    i0 = j0 = 0;
    i1 = dem->nx - 1;
    j1 = dem->ny - 1;
  }
  const double sym = ih__isom_symbol_factor(scale); /* 1.5 at 1:10000 (isom_style.h) */
  view v = {.x0 = dem->x0 + i0 * dem->dx, .y0 = dem->y0 - j0 * dem->dy, .mm = dpi / 25.4 * (sym > 0 ? sym : 1.0),
            .griv = grivation_deg * IH_PI / 180};
  v.px_per_u = dpi / 25.4 * 1000.0 / scale * u2m; /* 1 ground metre = 1000/scale paper mm */
  ih_status st = ih__mapmaker_png_size(path, (i1 - i0 + 1) * dem->dx * u2m, (j1 - j0 + 1) * dem->dy * u2m,
                                       scale, dpi, shade, budget, &v.w, &v.h, NULL, err);
  if (st) return st;
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, v.w, v.h);
  cairo_surface_t *hs = NULL;
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS || (shade && !(hs = hillshade(&v, dem)))) {
    cairo_surface_destroy(s);
    return ih_fail(err, IH_ERR_NOMEM, "%s: cannot make a %d x %d picture", path, v.w, v.h);
  }
  cairo_t *c = cairo_create(s);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  cairo_set_line_join(c, CAIRO_LINE_JOIN_ROUND);
  /* each object's style, looked up once */
  const ih_isom_style **style = malloc((map->count + 1) * sizeof *style);
  if (!style) {
    cairo_destroy(c);
    cairo_surface_destroy(s);
    if (hs) cairo_surface_destroy(hs);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  }
  for (size_t k = 0; k < map->count; k++) {
    const ih_map_object *o = &map->objects[k];
    style[k] = ih__isom_style(o->code);
    if (!style[k]) style[k] = ih__isom_style_fallback(o->geometry == IH_MAP_POINT);
  }
  for (int ink = 0; ink < IH_INKS; ink++) {
    double rgb[3];
    ih__isom_ink_rgb((ih_isom_ink)ink, rgb);
    cairo_set_source_rgb(c, rgb[0], rgb[1], rgb[2]);
    for (size_t k = 0; k < map->count; k++) {
      const ih_map_object *o = &map->objects[k];
      if (!o->nvertices) continue;
      for (size_t q = 0; q < style[k]->nparts; q++)
        if ((int)style[k]->parts[q].ink == ink) draw_part(c, &v, o, &style[k]->parts[q]);
    }
    if (hs && ink == IH_INK_BLUE_AREA) { /* the shade under the lines */
      cairo_save(c);
      cairo_set_operator(c, CAIRO_OPERATOR_MULTIPLY);
      cairo_set_source_surface(c, hs, 0, 0);
      cairo_paint(c);
      cairo_restore(c);
    }
  }
  free(style);
  cairo_destroy(c);
  if (hs) cairo_surface_destroy(hs);
  cairo_surface_flush(s);
  st = write_png(path, s, dpi, err);
  cairo_surface_destroy(s);
  return st;
}
