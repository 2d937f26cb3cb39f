/* tests/unit/test_map_png.c: the picture of `isohyp map --png` (src/pipeline/map_render.c,
 * styles src/map/isom_style.c) against the demo's planted truth (include/isohyp/demo.h)
 * and ISOM 2017-2's figures. The PNG is decoded by GDAL (libpng), not by cairo.
 *   1. The style table agrees with isohyp's .omap symbol set (src/map/isom.c, itself
 *      checked against Mapper's ISOM 2017-2 set): every styled code is in the set, the
 *      inks' CMYK are the set's colours, and the line widths, stripe and dot spacings are
 *      the set's in micrometres.
 *   2. The demo (400 m, default options but no hillshade) mapped with a PNG at 600 dpi:
 *      its size is ceil(extent / 15000 in inches x 600), the extent that of the cells
 *      with a height in the DEM's GeoTIFF (read by GDAL), its pHYs
 *      chunk says 600 dpi (23622 pixels a metre);
 *      pixels well inside the planted lake are ISOM blue, inside the planted buildings
 *      black, inside the planted open land yellow (401), rough open 50% yellow (403),
 *      the planted forest stands in their greens (406, 408, 410);
 *      along rows through the planted undergrowth (407 / 409) green stripes recur at
 *      ISOM's spacing (0.84 / 0.42 mm = 19.8 / 9.9 px at 600 dpi);
 *      beside the planted cliffs of 3 m (201) the tags are on the downhill side (the
 *      right of the planted face's direction, where the truth surface is lower): black
 *      there, none on the uphill side;
 *      the planted 1.5 m boulders are black dots.
 *   3. The same demo at 1:10000, 300 dpi: the size follows the scale, the undergrowth
 *      spacing is ISOM's x1.5 (ISOM 2017-2: all dimensions 150% at 1:10000).
 *   4. A picture too big for the memory budget, or over cairo's 32767 pixels a side, is
 *      refused before the DEM is built, with a message naming the file and --dpi, and
 *      leaves no file.
 *   5. With the hillshade the level lake is its blue times the shading of a flat cell. */
#define _GNU_SOURCE
#include <gdal.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "demo_fixture.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"
#include "base/ih_base.h"
#include "map/isom_style.h"
#include "map/map_internal.h"

/* ---- 1. the table against the .omap symbol set ---- */

static double attr(const char *xml, const char *name) {
  char key[64];
  snprintf(key, sizeof key, " %s=\"", name);
  const char *p = strstr(xml, key);
  return p ? atof(p + strlen(key)) : NAN;
}

static void check_table(void) {
  ih_symbol_set *set = NULL;
  ih_error err = {0};
  CHECK(ih_symbol_set_isom2017(15000, &set, &err) == IH_OK);
  if (!set) return;
  /* inks: each named colour of the set has the CMYK of the ink of that name */
  for (int i = 0; i < IH_INKS; i++) {
    const ih_isom_ink_def *d = ih__isom_ink((ih_isom_ink)i);
    int found = 0;
    for (size_t k = 0; k < set->ncolors; k++) {
      char nm[96];
      snprintf(nm, sizeof nm, "name=\"%s\"", d->name);
      if (!strstr(set->colors[k], nm)) continue;
      found = 1;
      const char *x = set->colors[k];
      CHECK_MSG(fabs(attr(x, "c") - d->c) < 1e-3 && fabs(attr(x, "m") - d->m) < 1e-3 &&
                    fabs(attr(x, "y") - d->y) < 1e-3 && fabs(attr(x, "k") - d->k) < 1e-3,
                "%s: %s", d->name, x);
    }
    CHECK_MSG(found, "ink %s is not a colour of the set", d->name);
  }
  const ih_isom_style *st;
  size_t n = ih__isom_styles(&st);
  CHECK(n >= 27);
  for (size_t k = 0; k < n; k++) {
    ih_symbol_info si;
    CHECK_MSG(ih_symbol_set_find(set, st[k].code, &si, &err) == IH_OK, "%s not in the set", st[k].code);
    const char *xml = NULL;
    for (size_t q = 0; q < set->nsymbols; q++)
      if (!strcmp(set->symbols[q].code, st[k].code)) xml = set->symbols[q].xml;
    if (!xml) continue;
    if (!st[k].nparts) { /* drawn as nothing: only a non-printing helper symbol may be */
      CHECK_MSG(strstr(xml, "is_helper_symbol=\"true\"") != NULL, "%s is not drawn but prints", st[k].code);
      continue;
    }
    const ih_isom_part *p = &st[k].parts[st[k].nparts - 1];
    const char *border = strstr(xml, "<border ");
    if (si.type == IH_SYMBOL_LINE && border) /* a line with borders (502, 511): drawn as its whole width */
      CHECK_MSG(fabs(attr(xml, "line_width") + 2 * (attr(border, "shift") + attr(border, "width") / 2) -
                     1000 * st[k].parts[0].width) < 1,
                "%s overall width", st[k].code);
    else if (si.type == IH_SYMBOL_LINE) /* the first line_width is the line's own */
      CHECK_MSG(fabs(attr(xml, "line_width") - 1000 * st[k].parts[0].width) < 1, "%s width", st[k].code);
    if (p->kind == IH_PART_STRIPES) {
      CHECK_MSG(fabs(attr(xml, "line_spacing") - 1000 * p->spacing) < 1, "%s spacing", st[k].code);
      CHECK_MSG(fabs(attr(xml, "line_width") - 1000 * p->width) < 1, "%s stripe width", st[k].code);
    }
    if (p->kind == IH_PART_DOTS) {
      CHECK_MSG(fabs(attr(xml, "line_spacing") - 1000 * p->spacing) < 1, "%s spacing", st[k].code);
      CHECK_MSG(fabs(attr(xml, "inner_radius") - 500 * p->size) < 1, "%s dot", st[k].code);
    }
    if (p->kind == IH_PART_DOT)
      CHECK_MSG(fabs(attr(xml, "inner_radius") - 500 * p->size) < 1, "%s dot", st[k].code);
  }
  ih_symbol_set_free(set);
}

/* ---- the picture ---- */

typedef struct pic {
  int w, h;
  unsigned char *rgb; /* w * h * 3 */
  double x0, y0, ppm; /* ground of the top-left corner, pixels a metre */
  double wm, hm;      /* the DEM's extent with heights, metres */
} pic;

static int read_png(const char *png, const char *tif, pic *p) {
  GDALDatasetH d = GDALOpen(png, GA_ReadOnly), t = GDALOpen(tif, GA_ReadOnly);
  if (!d || !t || GDALGetRasterCount(d) < 3) return 0;
  p->w = GDALGetRasterXSize(d);
  p->h = GDALGetRasterYSize(d);
  p->rgb = malloc((size_t)p->w * p->h * 3);
  int ok = p->rgb != NULL;
  int bands[3] = {1, 2, 3};
  if (ok)
    ok = GDALDatasetRasterIO(d, GF_Read, 0, 0, p->w, p->h, p->rgb, p->w, p->h, GDT_Byte, 3, bands, 3,
                             3 * p->w, 1) == CE_None;
  double gt[6];
  GDALGetGeoTransform(t, gt);
  /* the picture covers the DEM's cells with a height: their bounding box */
  int nx = GDALGetRasterXSize(t), ny = GDALGetRasterYSize(t), hasnd = 0;
  GDALRasterBandH band = GDALGetRasterBand(t, 1);
  double nd = GDALGetRasterNoDataValue(band, &hasnd);
  float *z = malloc((size_t)nx * ny * sizeof *z);
  int i0 = nx, i1 = -1, j0 = ny, j1 = -1;
  if (z && GDALRasterIO(band, GF_Read, 0, 0, nx, ny, z, nx, ny, GDT_Float32, 0, 0) == CE_None)
    for (int j = 0; j < ny; j++)
      for (int i = 0; i < nx; i++) {
        float v = z[(size_t)j * nx + i];
        if (isnan(v) || (hasnd && v == (float)nd)) continue;
        if (i < i0) i0 = i;
        if (i > i1) i1 = i;
        if (j < j0) j0 = j;
        if (j > j1) j1 = j;
      }
  free(z);
  p->x0 = gt[0] + i0 * gt[1];
  p->y0 = gt[3] + j0 * gt[5];
  p->wm = (i1 - i0 + 1) * gt[1];
  p->hm = (j1 - j0 + 1) * -gt[5];
  GDALClose(d);
  GDALClose(t);
  return ok;
}

/* The pixel at ground (x, y); NULL outside. */
static const unsigned char *at(const pic *p, double x, double y) {
  long i = (long)floor((x - p->x0) * p->ppm), j = (long)floor((p->y0 - y) * p->ppm);
  if (i < 0 || j < 0 || i >= p->w || j >= p->h) return NULL;
  return p->rgb + ((size_t)j * p->w + i) * 3;
}

static int near_rgb(const unsigned char *c, double r, double g, double b, int tol) {
  return c && abs(c[0] - (int)lround(255 * r)) <= tol && abs(c[1] - (int)lround(255 * g)) <= tol &&
         abs(c[2] - (int)lround(255 * b)) <= tol;
}

static int is_ink(const unsigned char *c, ih_isom_ink ink) {
  double rgb[3];
  ih__isom_ink_rgb(ink, rgb);
  return near_rgb(c, rgb[0], rgb[1], rgb[2], 12);
}

static int black(const unsigned char *c) { return c && c[0] < 50 && c[1] < 50 && c[2] < 50; }

/* The vegetation truth at (x, y) and all around it within r metres (8 directions). */
static int deep(const ih_demo_terrain *t, double x, double y, double r, int code) {
  if (ih_demo_vegetation_truth(t, x, y) != code) return 0;
  for (int k = 0; k < 8; k++)
    if (ih_demo_vegetation_truth(t, x + r * cos(k * IH_PI / 4), y + r * sin(k * IH_PI / 4)) != code) return 0;
  return 1;
}

static int run_map(const char *dir, const char *las, const char *tag, unsigned scale, double dpi,
                   size_t budget, int shade, ih_error *err) {
  char omap[512], png[512], tif[512];
  snprintf(omap, sizeof omap, "%s/%s.omap", dir, tag);
  snprintf(png, sizeof png, "%s/%s.png", dir, tag);
  snprintf(tif, sizeof tif, "%s/%s.tif", dir, tag);
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  CHECK(mo.png_dpi == 600);
  mo.out_omap = omap;
  mo.out_png = png;
  mo.out_dem = tif;
  mo.scale = scale;
  mo.png_dpi = dpi;
  mo.memory_budget = budget;
  mo.png_hillshade = shade;
  ih_mapmaker_summary s;
  const char *in[] = {las};
  ih_status st = ih_mapmaker_run(in, 1, &mo, &s, err);
  if (!st) printf("%s: %zu objects, picture %.2f s\n", tag, s.objects, s.seconds_png);
  ih_mapmaker_summary_free(&s);
  return st;
}

/* Median distance (pixels) between the starts of successive runs of stripe green along the
 * pixel rows through deep undergrowth of code; *share the green share of those pixels. */
static double stripe_period(const pic *p, const ih_demo_terrain *t, int code, double *share, size_t *rows) {
  double *d = malloc(sizeof(double) * 200000);
  size_t nd = 0, green = 0, all = 0;
  *rows = 0;
  for (int j = 0; j < p->h && nd < 190000; j += 7) {
    long last = -1, prev_in = 0;
    int prev_green = 0, any = 0;
    for (int i = 0; i < p->w; i++) {
      double x = p->x0 + (i + 0.5) / p->ppm, y = p->y0 - (j + 0.5) / p->ppm;
      int in = deep(t, x, y, 8, code);
      if (!in) {
        prev_in = 0;
        last = -1;
        continue;
      }
      const unsigned char *c = p->rgb + ((size_t)j * p->w + i) * 3;
      int g = is_ink(c, IH_INK_GREEN_UNDER);
      all++;
      green += g;
      any = 1;
      if (g && !prev_green && prev_in) {
        if (last >= 0 && nd < 190000) d[nd++] = i - last;
        last = i;
      }
      prev_green = g;
      prev_in = 1;
    }
    *rows += any;
  }
  *share = all ? (double)green / all : 0;
  double med = NAN;
  if (nd) {
    for (size_t a = 1; a < nd; a++) /* insertion sort is fine for a few thousand */
      for (size_t b = a; b > 0 && d[b - 1] > d[b]; b--) {
        double tmp = d[b];
        d[b] = d[b - 1];
        d[b - 1] = tmp;
      }
    med = d[nd / 2];
  }
  free(d);
  return med;
}

int main(void) {
  check_table();

  demo_fixture fx;
  if (demo_fixture_open(&fx, "png", 0)) return check_summary();
  const char *dir = fx.dir;
  const ih_demo_terrain *t = fx.t;
  const ih_demo_terrain_options to = fx.to;
  ih_error err = {0};
  char las[512], png[512], tif[512];
  demo_fixture_las(&fx, "demo.las", NULL, las, sizeof las);
  GDALAllRegister();

  /* 2. 1:15000, 600 dpi */
  CHECK_MSG(run_map(dir, las, "a", 15000, 600, 0, 0, &err) == IH_OK, "%s", err.message);
  snprintf(png, sizeof png, "%s/a.png", dir);
  snprintf(tif, sizeof tif, "%s/a.tif", dir);
  pic p = {0};
  CHECK(read_png(png, tif, &p));
  p.ppm = 600 / 25.4 * 1000.0 / 15000;
  {
    double wm = p.wm, hm = p.hm;
    int ew = (int)ceil(wm / 15000 / 0.0254 * 600 - 1e-6), eh = (int)ceil(hm / 15000 / 0.0254 * 600 - 1e-6);
    printf("picture %d x %d px for %.1f m x %.1f m (expected %d x %d)\n", p.w, p.h, wm, hm, ew, eh);
    CHECK(p.w == ew && p.h == eh);
    /* pHYs: 600 dpi = 23622 pixels a metre, unit metre */
    FILE *f = fopen(png, "rb");
    unsigned char b[64] = {0};
    CHECK(f && fread(b, 1, 54, f) == 54);
    if (f) fclose(f);
    const unsigned char *q = memmem(b, sizeof b, "pHYs", 4);
    CHECK(q != NULL);
    if (q) {
      uint32_t ppx = (uint32_t)q[4] << 24 | (uint32_t)q[5] << 16 | (uint32_t)q[6] << 8 | q[7];
      CHECK_MSG(ppx == 23622 && q[12] == 1, "pHYs %u", ppx);
    }
  }
  if (p.rgb) {
    /* the lake: 1 m samples at least 4 m inside the planted shore */
    size_t n = 0, ok = 0;
    for (double y = to.y0; y < to.y0 + to.height; y += 1)
      for (double x = to.x0; x < to.x0 + to.width; x += 1) {
        int in = 1;
        for (int k = 0; k < 9 && in; k++)
          in = ih_demo_terrain_is_water(t, x + (k ? 4 * cos(k * IH_PI / 4) : 0), y + (k ? 4 * sin(k * IH_PI / 4) : 0));
        if (!in) continue;
        n++;
        ok += is_ink(at(&p, x, y), IH_INK_BLUE_AREA);
      }
    printf("lake: %zu of %zu samples blue\n", ok, n);
    CHECK(n > 100 && ok >= 0.9 * n);
    /* the buildings: 0.5 m samples 1.5 m inside the planted walls */
    double corners[8 * 64];
    size_t nb = ih_demo_buildings(t, NULL);
    CHECK(nb >= 1 && nb <= 64);
    if (nb > 64) nb = 64;
    ih_demo_buildings(t, corners);
    n = ok = 0;
    for (double y = to.y0; y < to.y0 + to.height; y += 0.5)
      for (double x = to.x0; x < to.x0 + to.width; x += 0.5) {
        int b = ih_demo_building_truth(t, x, y);
        if (!b) continue;
        int in = 1;
        for (int k = 0; k < 8 && in; k++)
          in = ih_demo_building_truth(t, x + 1.5 * cos(k * IH_PI / 4), y + 1.5 * sin(k * IH_PI / 4)) == b;
        if (!in) continue;
        n++;
        ok += black(at(&p, x, y));
      }
    printf("buildings: %zu of %zu samples black\n", ok, n);
    CHECK(n > 50 && ok >= 0.9 * n);
    /* the plain area classes, 1 m samples 8 m inside the planted stands */
    const struct { int code; ih_isom_ink ink; } areas[] = {
        {401, IH_INK_YELLOW}, {403, IH_INK_YELLOW50}, {406, IH_INK_GREEN30},
        {408, IH_INK_GREEN60}, {410, IH_INK_GREEN}};
    for (size_t a = 0; a < sizeof areas / sizeof areas[0]; a++) {
      n = ok = 0;
      for (double y = to.y0; y < to.y0 + to.height; y += 1)
        for (double x = to.x0; x < to.x0 + to.width; x += 1)
          if (deep(t, x, y, 8, areas[a].code)) {
            n++;
            ok += is_ink(at(&p, x, y), areas[a].ink);
          }
      printf("%d: %zu of %zu samples in its colour\n", areas[a].code, ok, n);
      if (n) CHECK_MSG(ok >= 0.7 * n, "%d: %zu of %zu", areas[a].code, ok, n);
    }
    /* the undergrowth stripes */
    const struct { int code; double spacing, width; } under[] = {{407, 0.84, 0.12}, {409, 0.42, 0.14}};
    int stripes_seen = 0;
    for (size_t a = 0; a < 2; a++) {
      double share;
      size_t rows;
      double per = stripe_period(&p, t, under[a].code, &share, &rows);
      double want = under[a].spacing * 600 / 25.4;
      printf("%d: stripes every %.2f px (ISOM %.2f px), green share %.3f (ISOM %.3f) over %zu rows\n",
             under[a].code, per, want, share, under[a].width / under[a].spacing, rows);
      if (!rows) continue;
      stripes_seen++;
      CHECK_MSG(fabs(per - want) <= 1.0, "%d: period %.2f px, ISOM %.2f", under[a].code, per, want);
      CHECK_MSG(share > 0.5 * under[a].width / under[a].spacing && share < 2.0 * under[a].width / under[a].spacing,
                "%d: share %.3f", under[a].code, share);
    }
    CHECK(stripes_seen >= 1);
    /* cliffs of 2 m and more (201): tags on the downhill side */
    const ih_demo_cliff *cl;
    size_t nc = ih_demo_terrain_cliffs(t, &cl), n201 = 0;
    for (size_t k = 0; k < nc; k++) {
      if (cl[k].height < 2.5) continue;
      double dx = cl[k].x1 - cl[k].x0, dy = cl[k].y1 - cl[k].y0, L = hypot(dx, dy);
      double ux = dx / L, uy = dy / L, rx = uy, ry = -ux; /* right of the face's direction */
      /* the truth: the right is downhill */
      double mx = cl[k].x0 + 0.5 * dx, my = cl[k].y0 + 0.5 * dy;
      CHECK(ih_demo_terrain_height(t, mx + 4 * rx, my + 4 * ry) < ih_demo_terrain_height(t, mx - 4 * rx, my - 4 * ry));
      size_t right = 0, left = 0, m = 0;
      double off = 0.45e-3 * 15000; /* 0.45 mm: beyond the 0.35 mm line's edge, inside the tags */
      for (double s = 0.15 * L; s <= 0.85 * L; s += 0.05) {
        double x = cl[k].x0 + s * ux, y = cl[k].y0 + s * uy;
        right += black(at(&p, x + off * rx, y + off * ry));
        left += black(at(&p, x - off * rx, y - off * ry));
        m++;
      }
      printf("cliff %.1f m, %.0f m long: black %zu of %zu on the downhill side, %zu on the uphill side\n",
             cl[k].height, L, right, m, left);
      CHECK_MSG(right > 0.1 * m && left < 0.03 * m, "%zu / %zu of %zu", right, left, m);
      n201++;
    }
    CHECK(n201 >= 1);
    /* boulders: a black pixel within 1.5 m of each planted centre */
    const ih_demo_boulder *bo;
    size_t nbo = ih_demo_terrain_boulders(t, &bo), hit = 0;
    for (size_t k = 0; k < nbo; k++) {
      int found = 0;
      for (double ddx = -1.5; ddx <= 1.5 && !found; ddx += 0.25)
        for (double ddy = -1.5; ddy <= 1.5 && !found; ddy += 0.25) found = black(at(&p, bo[k].x + ddx, bo[k].y + ddy));
      hit += found;
    }
    printf("boulders: %zu of %zu black\n", hit, nbo);
    CHECK(nbo >= 1 && hit >= 0.8 * nbo);
  }
  free(p.rgb);

  /* 3. 1:10000 at 300 dpi */
  CHECK_MSG(run_map(dir, las, "b", 10000, 300, 0, 0, &err) == IH_OK, "%s", err.message);
  snprintf(png, sizeof png, "%s/b.png", dir);
  snprintf(tif, sizeof tif, "%s/b.tif", dir);
  pic q = {0};
  CHECK(read_png(png, tif, &q));
  q.ppm = 300 / 25.4 * 1000.0 / 10000;
  if (q.rgb) {
    int ew = (int)ceil(q.wm / 10000 / 0.0254 * 300 - 1e-6), eh = (int)ceil(q.hm / 10000 / 0.0254 * 300 - 1e-6);
    CHECK_MSG(q.w == ew && q.h == eh, "%d x %d px, expected %d x %d", q.w, q.h, ew, eh);
    double share;
    size_t rows;
    double per = stripe_period(&q, t, 407, &share, &rows), want = 1.5 * 0.84 * 300 / 25.4;
    printf("1:10000 407: stripes every %.2f px (ISOM x1.5: %.2f px) over %zu rows\n", per, want, rows);
    if (rows) CHECK_MSG(fabs(per - want) <= 1.0, "period %.2f px, want %.2f", per, want);
  }
  free(q.rgb);

  /* 5. --hillshade: Horn's shading multiplies the area inks; on the level lake it is
   * 0.55 + 0.45 sin 45 deg = 0.868 of the sun's full light, so blue (0, 255, 255) becomes
   * (0, 221, 221) */
  CHECK_MSG(run_map(dir, las, "h", 15000, 300, 0, 1, &err) == IH_OK, "%s", err.message);
  snprintf(png, sizeof png, "%s/h.png", dir);
  snprintf(tif, sizeof tif, "%s/h.tif", dir);
  pic hp = {0};
  CHECK(read_png(png, tif, &hp));
  hp.ppm = 300 / 25.4 * 1000.0 / 15000;
  if (hp.rgb) {
    size_t n = 0, ok = 0;
    int g = (int)(255 * (0.55 + 0.45 * sin(IH_PI / 4)));
    for (double y = to.y0; y < to.y0 + to.height; y += 1)
      for (double x = to.x0; x < to.x0 + to.width; x += 1) {
        int in = 1;
        for (int k = 0; k < 9 && in; k++)
          in = ih_demo_terrain_is_water(t, x + (k ? 5 * cos(k * IH_PI / 4) : 0), y + (k ? 5 * sin(k * IH_PI / 4) : 0));
        if (!in) continue;
        n++;
        const unsigned char *c = at(&hp, x, y);
        ok += c && c[0] <= 3 && abs(c[1] - g) <= 3 && abs(c[2] - g) <= 3;
      }
    printf("hillshade: %zu of %zu lake samples (0, %d, %d)\n", ok, n, g, g);
    CHECK(n > 100 && ok >= 0.9 * n);
  }
  free(hp.rgb);

  /* 4. too big: 9000 dpi of the 400 m demo is 9449² px, 341 MiB, over what a budget of
   * 256 MiB leaves beside the map (about 120 MiB); 40000 dpi is over cairo's 32767 px a
   * side whatever the budget */
  const struct { double dpi; size_t budget; } big[] = {{9000, (size_t)256 << 20}, {40000, 0}};
  for (int k = 0; k < 2; k++) {
    ih_error e4 = {0};
    ih_status st = run_map(dir, las, "c", 15000, big[k].dpi, big[k].budget, 0, &e4);
    printf("refused: %s\n", e4.message);
    CHECK(st == IH_ERR_ARG && strstr(e4.message, "--dpi") && strstr(e4.message, "c.png"));
    snprintf(png, sizeof png, "%s/c.png", dir);
    CHECK(access(png, F_OK) != 0);
  }

  demo_fixture_close(&fx);
  return check_summary();
}
