/* tests/unit/test_dem_area.c: the DEM stage's area in memory (ih_dem_options.area,
 * dem.h) keeps exactly the tiles, with exactly the same cells (values and missing
 * cells, bit for bit), as the same area read from a GeoJSON file by OGR (the path
 * `isohyp dem --polygon` takes), on ../shared/data/lidar/lasR_bcts_1.laz in 50 m tiles:
 *   - a polygon: a tilted quadrilateral with a hole large enough to drop whole tiles
 *     (the outline given open, the hole closed, as the header allows);
 *   - a bounding box, also against the tiles chosen by hand: those whose core
 *     [x0, x0 + T] x [y0, y0 + T] overlaps the box (closed intervals).
 * Every kept tile is also the tile of the run without an area: the area only selects. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dem_testutil.h"
#include "isohyp/dem.h"

static int find(const dem_store *s, int32_t i, int32_t j) {
  for (int k = 0; k < s->n; k++)
    if (s->t[k].i == i && s->t[k].j == j) return k;
  return -1;
}

static int same_raster(const ih_raster *a, const ih_raster *b) {
  return a->nx == b->nx && a->ny == b->ny && a->x0 == b->x0 && a->y0 == b->y0 &&
         !memcmp(a->z, b->z, a->nx * a->ny * sizeof *a->z);
}

/* Tiles of b are exactly the tiles of a (same set, same cells). */
static int same_tiles(const dem_store *a, const dem_store *b) {
  if (a->n != b->n) return 0;
  for (int k = 0; k < a->n; k++) {
    int m = find(b, a->t[k].i, a->t[k].j);
    if (m < 0 || !same_raster(&a->r[k], &b->r[m])) return 0;
  }
  return 1;
}

/* Every tile of part is the full run's tile. */
static int subset_of(const dem_store *part, const dem_store *full) {
  for (int k = 0; k < part->n; k++) {
    int m = find(full, part->t[k].i, part->t[k].j);
    if (m < 0 || !same_raster(&part->r[k], &full->r[m])) return 0;
  }
  return 1;
}

static ih_status run(const char *input, const char *polygon, const ih_dem_area_shape *area,
                     dem_store *s, ih_dem_summary *sum, ih_error *err) {
  ih_dem_options o;
  ih_dem_options_default(&o);
  o.res = 0.5;
  o.tile_cells = 100;
  o.threads = 2;
  o.polygon = polygon;
  if (area) o.area = *area;
  ih_dem_callbacks cb = {NULL, dem_store_keep};
  memset(sum, 0, sizeof *sum);
  const char *in[1] = {input};
  return ih_dem_build(in, 1, &o, &cb, s, sum, err);
}

/* A GeoJSON FeatureCollection of one Polygon with these rings (each written closed). */
static int write_geojson(const char *path, const double *xy, const size_t *ring_n, size_t rings) {
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\","
             "\"properties\":{},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[");
  for (size_t r = 0; r < rings; r++) {
    size_t n = ring_n[r];
    fprintf(f, "%s[", r ? "," : "");
    for (size_t k = 0; k < n; k++) fprintf(f, "[%.17g,%.17g],", xy[2 * k], xy[2 * k + 1]);
    if (xy[0] != xy[2 * (n - 1)] || xy[1] != xy[2 * (n - 1) + 1])
      fprintf(f, "[%.17g,%.17g],", xy[0], xy[1]);
    fseek(f, -1, SEEK_CUR); /* the last comma */
    fprintf(f, "]");
    xy += 2 * n;
  }
  fprintf(f, "]}}]}\n");
  return fclose(f);
}

int main(void) {
  const char *shared = check_shared();
  char input[1024], path[1100];
  snprintf(input, sizeof input, "%s/data/lidar/lasR_bcts_1.laz", shared);
  const char *tmp = getenv("TMPDIR");
  snprintf(path, sizeof path, "%s/isohyp_test_dem_area_%d.geojson", tmp ? tmp : "/tmp",
           (int)getpid());
  static dem_store full, from_file, in_memory;
  ih_dem_summary sum;
  ih_error err = {0};
  ih_status st = run(input, NULL, NULL, &full, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  const double T = sum.tile_size_units, ox = sum.origin_x, oy = sum.origin_y;
  /* the survey's tile extent */
  const double X0 = ox + sum.tile_min_i * T, Y0 = oy + sum.tile_min_j * T;
  const double X1 = ox + (sum.tile_max_i + 1) * T, Y1 = oy + (sum.tile_max_j + 1) * T;
  ih_dem_summary_free(&sum);
  CHECK_MSG(full.n >= 20, "%d tiles without an area", full.n);
  const double W = X1 - X0, H = Y1 - Y0;

  /* ---- a polygon with a hole ---- */
  const double xy[] = {
      /* outline, tilted, open (the library closes it) */
      X0 + 0.05 * W, Y0 + 0.20 * H, X0 + 0.80 * W, Y0 + 0.02 * H, X0 + 0.90 * W, Y0 + 0.85 * H,
      X0 + 0.15 * W, Y0 + 0.95 * H,
      /* a hole of 2.1 x 2.1 tiles around the middle, closed */
      X0 + 0.5 * W - 1.05 * T, Y0 + 0.5 * H - 1.05 * T, X0 + 0.5 * W + 1.05 * T, Y0 + 0.5 * H - 1.05 * T,
      X0 + 0.5 * W + 1.05 * T, Y0 + 0.5 * H + 1.05 * T, X0 + 0.5 * W - 1.05 * T, Y0 + 0.5 * H + 1.05 * T,
      X0 + 0.5 * W - 1.05 * T, Y0 + 0.5 * H - 1.05 * T};
  const size_t ring_n[] = {4, 5};
  CHECK(write_geojson(path, xy, ring_n, 2) == 0);
  st = run(input, path, NULL, &from_file, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  ih_dem_summary_free(&sum);
  ih_dem_area_shape poly = {.kind = IH_DEM_AREA_POLYGON, .xy = xy, .ring_n = ring_n, .rings = 2};
  st = run(input, NULL, &poly, &in_memory, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  ih_dem_summary_free(&sum);
  CHECK_MSG(from_file.n > 0 && from_file.n < full.n, "the polygon keeps %d of %d tiles",
            from_file.n, full.n);
  /* the tile at the hole's centre lies wholly inside the hole: dropped */
  int32_t ci = (int32_t)floor((X0 + 0.5 * W - ox) / T), cj = (int32_t)floor((Y0 + 0.5 * H - oy) / T);
  CHECK_MSG(find(&full, ci, cj) >= 0 && find(&from_file, ci, cj) < 0,
            "tile %d,%d inside the hole is dropped", ci, cj);
  CHECK_MSG(same_tiles(&from_file, &in_memory), "polygon: %d tiles from the file, %d in memory",
            from_file.n, in_memory.n);
  CHECK(subset_of(&in_memory, &full));
  dem_store_free(&from_file);
  dem_store_free(&in_memory);

  /* ---- a bounding box ---- */
  const double box[4] = {X0 + 0.3 * W, Y0 + 0.25 * H, X0 + 0.6 * W, Y0 + 0.7 * H};
  const double box_ring[] = {box[0], box[1], box[2], box[1], box[2], box[3], box[0], box[3]};
  const size_t box_n[] = {4};
  CHECK(write_geojson(path, box_ring, box_n, 1) == 0);
  st = run(input, path, NULL, &from_file, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  ih_dem_summary_free(&sum);
  ih_dem_area_shape bx = {.kind = IH_DEM_AREA_BOX, .box = {box[0], box[1], box[2], box[3]}};
  st = run(input, NULL, &bx, &in_memory, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  ih_dem_summary_free(&sum);
  CHECK_MSG(same_tiles(&from_file, &in_memory), "box: %d tiles from the file, %d in memory",
            from_file.n, in_memory.n);
  CHECK(subset_of(&in_memory, &full));
  int expected = 0, missing = 0;
  for (int k = 0; k < full.n; k++) {
    double x0 = ox + full.t[k].i * T, y0 = oy + full.t[k].j * T;
    if (x0 <= box[2] && x0 + T >= box[0] && y0 <= box[3] && y0 + T >= box[1]) {
      expected++;
      missing += find(&in_memory, full.t[k].i, full.t[k].j) < 0;
    }
  }
  CHECK_MSG(expected == in_memory.n && missing == 0, "box: %d tiles expected, %d kept, %d missing",
            expected, in_memory.n, missing);
  CHECK(expected > 0 && expected < full.n);

  /* ---- an area that misses the data, and both forms at once ---- */
  ih_dem_area_shape away = {.kind = IH_DEM_AREA_BOX, .box = {X1 + 1000, Y1 + 1000, X1 + 1100, Y1 + 1100},
                            .name = "the test area"};
  dem_store_free(&in_memory);
  st = run(input, NULL, &away, &in_memory, &sum, &err);
  ih_dem_summary_free(&sum);
  CHECK_MSG(st == IH_ERR_EMPTY && strstr(err.message, "the test area: the area polygon does not touch"),
            "%d %s", (int)st, err.message);
  dem_store_free(&in_memory);
  st = run(input, path, &bx, &in_memory, &sum, &err);
  ih_dem_summary_free(&sum);
  CHECK_MSG(st == IH_ERR_ARG, "%d %s", (int)st, err.message);

  unlink(path);
  dem_store_free(&full);
  dem_store_free(&from_file);
  dem_store_free(&in_memory);
  return check_summary();
}
