/* fuzz/fuzz_crs.c: libFuzzer target for ih_crs_from_las on hostile CRS records: the
 * GeoTIFF GeoKeyDirectory (LASF_Projection 34735), its doubles (34736) and ASCII (34737),
 * the OGC WKT VLR (LASF_Projection 2112) and liblas's WKT (liblas 2112), in any number
 * and combination, wrapped into a minimal LAS header so that the real header parser
 * finds them.
 *
 * Input: byte 0: bit 0 LAS 1.4 (else 1.2), bit 1 the global-encoding WKT bit, bits 2-3
 * the header bounds handed to ih_crs_check_bounds (projected, lon/lat, geocentric,
 * zero), bit 4 also transform a point to EPSG:4326, bit 5 a 24-byte warnings buffer
 * (truncation); then up to 16 records [u8 kind][u16 length LE][payload]: kind % 6 =
 * 0 GeoKeys, 1 doubles, 2 ASCII, 3 WKT, 4 liblas WKT, 5 another VLR. A length past the
 * end takes what is left. PROJ does the geodesy; what is fuzzed is isohyp's decoding of
 * the records and its handling of what PROJ returns. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/crs.h"
#include "isohyp/las.h"
#include "lidar/las_internal.h"

static void put16(uint8_t *p, unsigned v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
static void put32(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}
static void putd(uint8_t *p, double d) { memcpy(p, &d, 8); } /* little-endian host */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  unsigned flags = data[0];
  int v14 = flags & 1;
  size_t hsize = v14 ? 375 : 227;
  uint8_t *f = calloc(1, hsize + 16 * (54 + 65535));
  if (!f) abort();
  size_t pos = hsize, at = 1;
  unsigned nv = 0;
  static const struct { const char *user; unsigned id; } kinds[6] = {
      {"LASF_Projection", 34735}, {"LASF_Projection", 34736}, {"LASF_Projection", 34737},
      {"LASF_Projection", 2112},  {"liblas", 2112},           {"isohyp", 1}};
  while (nv < 16 && at + 3 <= size) {
    unsigned kind = data[at] % 6;
    size_t len = (size_t)data[at + 1] | (size_t)data[at + 2] << 8;
    at += 3;
    if (len > size - at) len = size - at;
    uint8_t *v = f + pos;
    memcpy(v + 2, kinds[kind].user, strlen(kinds[kind].user));
    put16(v + 18, kinds[kind].id);
    put16(v + 20, (unsigned)len);
    memcpy(v + 54, data + at, len);
    pos += 54 + len;
    at += len;
    nv++;
  }
  memcpy(f, "LASF", 4);
  put16(f + 6, flags & 2 ? 0x10 : 0);
  f[24] = 1;
  f[25] = v14 ? 4 : 2;
  put16(f + 94, (unsigned)hsize);
  put32(f + 96, (uint32_t)pos);
  put32(f + 100, nv);
  f[104] = v14 ? 6 : 0;
  put16(f + 105, v14 ? 30 : 20);
  static const double bounds[4][6] = {
      {500100, 500000, 6400100, 6400000, 300, 100}, /* max x, min x, max y, ... */
      {10.5, 10.4, 59.4, 59.3, 50, 10},
      {3100000, 3000000, 1100000, 1000000, 5500000, 5400000},
      {0, 0, 0, 0, 0, 0}};
  const double *bd = bounds[(flags >> 2) & 3];
  for (int i = 0; i < 3; i++) {
    putd(f + 131 + 8 * i, 0.01);
    putd(f + 179 + 16 * i, bd[2 * i]);
    putd(f + 187 + 16 * i, bd[2 * i + 1]);
  }

  ih_las_header h;
  ih_error err;
  if (ih__las_header_parse(f, pos, "fuzz", &h, &err)) abort(); /* built valid */
  char warn[4096];
  size_t wsize = flags & 32 ? 24 : sizeof warn;
  ih_crs *crs;
  if (ih_crs_from_las(&h, "fuzz", &crs, warn, wsize, &err) == IH_OK) {
    if (strlen(warn) >= wsize) abort();
    if (crs) {
      char d[512];
      ih_crs_describe(crs, d, sizeof d);
      (void)ih_crs_epsg(crs);
      (void)ih_crs_declared_epsg(crs);
      (void)ih_crs_vertical_epsg(crs);
      (void)ih_crs_unit_to_metre(crs);
      (void)ih_crs_vertical_unit_to_metre(crs);
      if (!ih_crs_name(crs) || !ih_crs_unit_name(crs) || !ih_crs_warnings(crs)) abort();
      const char *w = ih_crs_wkt(crs);
      if (w) (void)strlen(w);
      double mn[3] = {bd[1], bd[3], bd[5]}, mx[3] = {bd[0], bd[2], bd[4]};
      char bw[1024] = "";
      ih_crs_check_bounds(crs, mn, mx, "fuzz", bw, sizeof bw);
      if (flags & 16 && w) {
        double x = mn[0], y = mn[1];
        ih_crs_transform_to(crs, "EPSG:4326", &x, &y, 1, &err);
      }
      ih_crs_free(crs);
    }
  }
  ih__las_header_free(&h);
  free(f);
  return 0;
}
