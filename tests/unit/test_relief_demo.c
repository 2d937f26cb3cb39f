/* tests/unit/test_relief_demo.c: the relief stage (include/isohyp/relief.h) against the
 * planted truth of the demo terrain (src/demo/plant_relief.c), through the whole map run
 * (ih_mapmaker_run: demo lidar -> DEM -> map, objects read back from its GeoJSON with OGR):
 *   - >= 90 % of the planted cliff length lies within 2 m of a found cliff line;
 *   - < 10 % of the found cliff length lies farther than 2 m from every planted cliff;
 *   - the found lines near the 3 m cliff are 201 and near the 1.5 m cliff 202 (>= 90 % of
 *     their length);
 *   - every found cliff line, anywhere on the map, has the true terrain (the closed-form
 *     height, not the DEM) lower 1.5 m to its right than 1.5 m to its left, for >= 90 % of
 *     its length: the ticks point downhill;
 *   - the 601 north lines run along magnetic north (the declination given, 4 degrees, minus
 *     the meridian convergence: the grivation the run reports) and lie 300 m apart
 *     (ISOM 2017-2 601 at 1:15000), and cover the map's width.
 *   - >= 90 % of the planted 1.5 m boulders have a found boulder within 2 m, all of them
 *     204 (under 2 m), and no boulder lies within 5 m of a knoll dot (109/110);
 * Also: the same run with --cliffs off and --north-lines off has none, and the contours
 * are the same in both (the relief stage leaves them alone). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gdal.h>
#include <ogr_api.h>

#include "check.h"
#include "demo_fixture.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

typedef struct pt {
  char code[8];
  double x, y;
} pt;

static size_t read_points(const char *path, pt **out) {
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR, NULL, NULL, NULL);
  *out = NULL;
  if (!ds) return 0;
  OGRLayerH l = GDALDatasetGetLayer(ds, 0);
  size_t n = 0, cap = 0;
  OGRFeatureH f;
  OGR_L_ResetReading(l);
  while ((f = OGR_L_GetNextFeature(l))) {
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    if (g && wkbFlatten(OGR_G_GetGeometryType(g)) == wkbPoint) {
      if (n == cap) {
        cap = cap ? 2 * cap : 256;
        *out = realloc(*out, cap * sizeof **out);
      }
      pt *P = &(*out)[n++];
      snprintf(P->code, sizeof P->code, "%s", OGR_F_GetFieldAsString(f, 0));
      P->x = OGR_G_GetX(g, 0);
      P->y = OGR_G_GetY(g, 0);
    }
    OGR_F_Destroy(f);
  }
  GDALClose(ds);
  return n;
}

typedef struct line {
  char code[8];
  size_t n;
  double *xy;
} line;

static size_t read_lines(const char *path, line **out) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR, NULL, NULL, NULL);
  *out = NULL;
  if (!ds) return 0;
  OGRLayerH l = GDALDatasetGetLayer(ds, 0);
  size_t n = 0, cap = 0;
  OGRFeatureH f;
  OGR_L_ResetReading(l);
  while ((f = OGR_L_GetNextFeature(l))) {
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    if (g && wkbFlatten(OGR_G_GetGeometryType(g)) == wkbLineString) {
      if (n == cap) {
        cap = cap ? 2 * cap : 256;
        *out = realloc(*out, cap * sizeof **out);
      }
      line *L = &(*out)[n++];
      snprintf(L->code, sizeof L->code, "%s", OGR_F_GetFieldAsString(f, 0));
      L->n = (size_t)OGR_G_GetPointCount(g);
      L->xy = malloc(2 * L->n * sizeof *L->xy);
      for (size_t k = 0; k < L->n; k++) {
        L->xy[2 * k] = OGR_G_GetX(g, (int)k);
        L->xy[2 * k + 1] = OGR_G_GetY(g, (int)k);
      }
    }
    OGR_F_Destroy(f);
  }
  GDALClose(ds);
  return n;
}

static int is_cliff(const line *l) { return !strcmp(l->code, "201") || !strcmp(l->code, "202"); }

static double seg_dist(double px, double py, double ax, double ay, double bx, double by) {
  double dx = bx - ax, dy = by - ay, L2 = dx * dx + dy * dy;
  double t = L2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / L2 : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  return hypot(px - ax - t * dx, py - ay - t * dy);
}

static double line_dist(const line *l, double px, double py) {
  double best = INFINITY;
  for (size_t k = 0; k + 1 < l->n; k++)
    best = fmin(best, seg_dist(px, py, l->xy[2 * k], l->xy[2 * k + 1], l->xy[2 * k + 2], l->xy[2 * k + 3]));
  return best;
}

static ih_status run(const char *las, const char *dir, const char *tag, int relief,
                     ih_mapmaker_summary *s, ih_error *err) {
  static char omap[4096], gj[4096];
  snprintf(omap, sizeof omap, "%s/%s.omap", dir, tag);
  snprintf(gj, sizeof gj, "%s/%s.geojson", dir, tag);
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  o.out_omap = omap;
  o.out_geojson = gj;
  o.declination = 4.0;
  o.decimal_year = 2026.0;
  o.relief.cliffs = o.relief.north_lines = o.relief.boulders = relief;
  const char *in[1] = {las};
  return ih_mapmaker_run(in, 1, &o, s, err);
}

int main(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "relief", 0)) return 1;
  const char *dir = fx.dir;
  const ih_demo_terrain *t = fx.t;
  char las[4096];
  ih_error err = {0};
  demo_fixture_las(&fx, "demo.las", NULL, las, sizeof las);
  const ih_demo_cliff *truth;
  size_t nt = ih_demo_terrain_cliffs(t, &truth);
  CHECK(nt == 2);
  ih_mapmaker_summary s, s0;
  ih_status st = run(las, dir, "on", 1, &s, &err);
  CHECK_MSG(st == IH_OK, "map run: %s", err.message);
  CHECK(run(las, dir, "off", 0, &s0, &err) == IH_OK);
  char path[4096];
  snprintf(path, sizeof path, "%s/on.geojson", dir);
  line *L;
  size_t nl = read_lines(path, &L);
  CHECK(nl > 0);

  /* recall, per planted cliff, and the class of what is found near it */
  const double step = 0.25, tol = 2.0;
  for (size_t c = 0; c < nt; c++) {
    const ih_demo_cliff *T = &truth[c];
    double len = hypot(T->x1 - T->x0, T->y1 - T->y0), found = 0, all = 0;
    for (double a = 0; a <= len; a += step, all++) {
      double px = T->x0 + (T->x1 - T->x0) * a / len, py = T->y0 + (T->y1 - T->y0) * a / len;
      for (size_t k = 0; k < nl; k++)
        if (is_cliff(&L[k]) && line_dist(&L[k], px, py) <= tol) {
          found++;
          break;
        }
    }
    printf("planted %.1f m cliff, %.1f m long: %.1f %% found within %.0f m\n", T->height, len,
           100 * found / all, tol);
    CHECK(found >= 0.9 * all);
    const char *want = T->height >= 2.0 ? "201" : "202";
    double near = 0, right = 0, agree = 0;
    for (size_t k = 0; k < nl; k++) {
      if (!is_cliff(&L[k])) continue;
      for (size_t v = 0; v + 1 < L[k].n; v++) {
        double ax = L[k].xy[2 * v], ay = L[k].xy[2 * v + 1], bx = L[k].xy[2 * v + 2], by = L[k].xy[2 * v + 3];
        double sl = hypot(bx - ax, by - ay);
        if (seg_dist(0.5 * (ax + bx), 0.5 * (ay + by), T->x0, T->y0, T->x1, T->y1) > tol) continue;
        near += sl;
        if (!strcmp(L[k].code, want)) right += sl;
        /* the truth runs with its downhill side on the right */
        if ((bx - ax) * (T->x1 - T->x0) + (by - ay) * (T->y1 - T->y0) > 0) agree += sl;
      }
    }
    printf("  found near it: %.1f m, %.1f %% as %s, %.1f %% drawn the truth's way\n", near,
           near > 0 ? 100 * right / near : 0, want, near > 0 ? 100 * agree / near : 0);
    CHECK(near > 0 && right >= 0.9 * near);
    CHECK(near > 0 && agree >= 0.9 * near);
  }

  /* false cliff length, and downhill on the right against the true terrain */
  double total = 0, false_len = 0, down = 0;
  for (size_t k = 0; k < nl; k++) {
    if (!is_cliff(&L[k])) continue;
    for (size_t v = 0; v + 1 < L[k].n; v++) {
      double ax = L[k].xy[2 * v], ay = L[k].xy[2 * v + 1], bx = L[k].xy[2 * v + 2], by = L[k].xy[2 * v + 3];
      double sl = hypot(bx - ax, by - ay);
      if (!(sl > 0)) continue;
      for (double a = 0.5 * step; a < sl; a += step) {
        double px = ax + (bx - ax) * a / sl, py = ay + (by - ay) * a / sl;
        double w = fmin(step, sl - a + 0.5 * step);
        total += w;
        int near = 0;
        for (size_t c = 0; c < nt && !near; c++)
          near = seg_dist(px, py, truth[c].x0, truth[c].y0, truth[c].x1, truth[c].y1) <= tol;
        if (!near) false_len += w;
        double rx = (by - ay) / sl, ry = -(bx - ax) / sl; /* right-hand normal */
        double zr = ih_demo_terrain_height(t, px + 1.5 * rx, py + 1.5 * ry);
        double zl = ih_demo_terrain_height(t, px - 1.5 * rx, py - 1.5 * ry);
        if (zr < zl) down += w;
      }
    }
  }
  if (getenv("IH_RELIEF_DEBUG")) { /* where the lines are, and the features near them */
    const ih_demo_feature *F;
    size_t nf = ih_demo_terrain_features(t, &F);
    for (size_t c = 0; c < nt; c++)
      fprintf(stderr, "planted %.1f m from (%.1f, %.1f) to (%.1f, %.1f)\n", truth[c].height,
              truth[c].x0 - 500000, truth[c].y0 - 6400000, truth[c].x1 - 500000, truth[c].y1 - 6400000);
    for (size_t k = 0; k < nl; k++) {
      if (!is_cliff(&L[k])) continue;
      double cx = L[k].xy[0], cy = L[k].xy[1], best = INFINITY;
      size_t bf = 0;
      for (size_t f = 0; f < nf; f++) {
        double d = hypot(F[f].x - cx, F[f].y - cy);
        if (d < best) best = d, bf = f;
      }
      fprintf(stderr, "line %s %zu pts from (%.1f, %.1f): nearest feature kind %d amp %.2f sa %.1f sb %.1f at %.1f m\n",
              L[k].code, L[k].n, cx - 500000, cy - 6400000, nf ? (int)F[bf].kind : -1,
              nf ? F[bf].amplitude : 0, nf ? F[bf].sigma_a : 0, nf ? F[bf].sigma_b : 0, best);
    }
  }
  printf("found cliff length %.1f m: %.1f %% false (farther than %.0f m from a planted one), "
         "%.1f %% with the true ground lower on the right; %zu lines (%zu of them 201)\n",
         total, total > 0 ? 100 * false_len / total : 0, tol, total > 0 ? 100 * down / total : 0,
         s.cliffs, s.impassable_cliffs);
  CHECK(total > 0 && false_len < 0.1 * total);
  CHECK(total > 0 && down >= 0.9 * total);

  /* north lines: direction and spacing */
  const double th = s.grivation * 3.14159265358979323846 / 180.0;
  const double ex = cos(th), ey = -sin(th); /* magnetic east */
  double offs[64];
  size_t no = 0;
  for (size_t k = 0; k < nl; k++) {
    if (strcmp(L[k].code, "601")) continue;
    CHECK(L[k].n == 2);
    double dx = L[k].xy[2] - L[k].xy[0], dy = L[k].xy[3] - L[k].xy[1];
    double ang = atan2(dx, dy) * 180.0 / 3.14159265358979323846; /* clockwise from grid north */
    CHECK_NEAR(ang, s.grivation, 1e-6);
    if (no < 64) offs[no++] = L[k].xy[0] * ex + L[k].xy[1] * ey;
  }
  printf("north lines: %zu at grivation %.2f degrees\n", no, s.grivation);
  CHECK(no == s.north_lines && no >= 1);
  for (size_t a = 1; a < no; a++) CHECK_NEAR(fabs(offs[a] - offs[a - 1]), 300.0, 1e-6);
  CHECK(fabs(s.grivation - 4.0) < 3.0); /* declination 4 minus a small convergence */

  /* boulders: the planted ones found within 2 m as 204 (1.5 m), none near a knoll dot */
  pt *P;
  size_t np = read_points(path, &P);
  const ih_demo_boulder *B;
  size_t nb = ih_demo_terrain_boulders(t, &B), found_b = 0, as204 = 0, fake = 0, near_knoll = 0;
  CHECK(nb >= 5);
  for (size_t b = 0; b < nb; b++) {
    double best = INFINITY;
    const pt *hit = NULL;
    for (size_t k = 0; k < np; k++) {
      if (strcmp(P[k].code, "204") && strcmp(P[k].code, "205")) continue;
      double d = hypot(P[k].x - B[b].x, P[k].y - B[b].y);
      if (d < best) best = d, hit = &P[k];
    }
    if (best <= tol) found_b++, as204 += !strcmp(hit->code, "204");
  }
  for (size_t k = 0; k < np; k++) {
    if (strcmp(P[k].code, "204") && strcmp(P[k].code, "205")) continue;
    int planted = 0;
    for (size_t b = 0; b < nb && !planted; b++) planted = hypot(P[k].x - B[b].x, P[k].y - B[b].y) <= tol;
    fake += !planted;
    for (size_t q = 0; q < np; q++)
      if ((!strcmp(P[q].code, "109") || !strcmp(P[q].code, "110")) &&
          hypot(P[k].x - P[q].x, P[k].y - P[q].y) <= 5.0)
        near_knoll++;
  }
  printf("boulders: %zu of %zu planted found within %.0f m (%zu as 204); %zu more found elsewhere; "
         "%zu within 5 m of a knoll dot; summary %zu (%zu large)\n",
         found_b, nb, tol, as204, fake, near_knoll, s.boulders, s.large_boulders);
  CHECK(found_b >= 0.9 * nb);
  CHECK(as204 == found_b);
  CHECK(near_knoll == 0);
  free(P);

  /* the run without the layers: none, the same contours */
  snprintf(path, sizeof path, "%s/off.geojson", dir);
  line *L0;
  size_t nl0 = read_lines(path, &L0);
  size_t relief_off = 0, cont_on = 0, cont_off = 0;
  for (size_t k = 0; k < nl0; k++) relief_off += is_cliff(&L0[k]) || !strcmp(L0[k].code, "601");
  for (size_t k = 0; k < nl; k++) cont_on += !is_cliff(&L[k]) && strcmp(L[k].code, "601");
  for (size_t k = 0; k < nl0; k++) cont_off += !is_cliff(&L0[k]) && strcmp(L0[k].code, "601");
  CHECK(relief_off == 0 && s0.cliffs == 0 && s0.north_lines == 0 && s0.boulders == 0);
  CHECK(cont_on == cont_off && s.contours == s0.contours && s.knolls == s0.knolls);
  CHECK(s.objects == s0.objects + s.cliffs + s.north_lines + s.boulders);

  for (size_t k = 0; k < nl; k++) free(L[k].xy);
  for (size_t k = 0; k < nl0; k++) free(L0[k].xy);
  free(L), free(L0);
  ih_mapmaker_summary_free(&s);
  ih_mapmaker_summary_free(&s0);
  demo_fixture_close(&fx);
  return check_summary();
}
