/* src/contour/contour_geojson.c: writing a contour set as GeoJSON (RFC 7946 layout, with
 * the pre-RFC "crs" member for CRSs other than WGS 84, as GDAL's GeoJSON driver writes
 * and reads it).
 *
 * Written here rather than through OGR's GeoJSON driver: that driver builds a json-c
 * object per coordinate and spends about 3 us per vertex, which made it 80-90% of
 * `isohyp contours` (and of gdal_contour) on a large DEM; this streaming writer prints
 * the same 15 significant digits as OGR at a small fraction of the cost. The files are
 * read back by ogrinfo in the tests. The caller (contour_ogr.c) does the temporary name
 * and the rename.
 */
#include <math.h>
#include <ogr_srs_api.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contour/contour_internal.h"

static const uint64_t P10[] = {1ULL,
                               10ULL,
                               100ULL,
                               1000ULL,
                               10000ULL,
                               100000ULL,
                               1000000ULL,
                               10000000ULL,
                               100000000ULL,
                               1000000000ULL,
                               10000000000ULL,
                               100000000000ULL,
                               1000000000000ULL,
                               10000000000000ULL,
                               100000000000000ULL,
                               1000000000000000ULL};

/* v with 15 significant digits, trailing zeros dropped; `real` forces a decimal point
 * so that readers type the field as real. Returns the end of the text. */
static char *put_num(char *p, double v, int real) {
  double a = fabs(v);
  if (!(a < 1e15) || (a != 0 && a < 1e-3)) {
    p += snprintf(p, 32, "%.15g", v);
    return p;
  }
  int id = 1;
  while (id < 15 && a >= (double)P10[id]) id++;
  int dec = 15 - id;
  uint64_t m = (uint64_t)llround(a * (double)P10[dec]);
  uint64_t ip = m / P10[dec], fp = m % P10[dec];
  if (v < 0 && m) *p++ = '-';
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = (char)('0' + ip % 10);
    ip /= 10;
  } while (ip);
  while (n) *p++ = tmp[--n];
  if (fp) {
    while (fp % 10 == 0) {
      fp /= 10;
      dec--;
    }
    *p++ = '.';
    for (int k = dec - 1; k >= 0; k--) {
      p[k] = (char)('0' + fp % 10);
      fp /= 10;
    }
    p += dec;
  } else if (real) {
    *p++ = '.';
    *p++ = '0';
  }
  return p;
}

/* The "crs" member's name for the WKT, or "" when it has no EPSG code. */
static void crs_name(const char *wkt, char *out, size_t n) {
  out[0] = '\0';
  if (!wkt || !*wkt) return;
  OGRSpatialReferenceH s = OSRNewSpatialReference(wkt);
  if (!s) return;
  if (OSRAutoIdentifyEPSG(s) == OGRERR_NONE || OSRGetAuthorityCode(s, NULL)) {
    const char *auth = OSRGetAuthorityName(s, NULL), *code = OSRGetAuthorityCode(s, NULL);
    if (auth && code && !strcmp(auth, "EPSG")) {
      if (!strcmp(code, "4326")) snprintf(out, n, "urn:ogc:def:crs:OGC:1.3:CRS84");
      else snprintf(out, n, "urn:ogc:def:crs:EPSG::%s", code);
    }
  }
  OSRDestroySpatialReference(s);
}

ih_status ih__contours_write_geojson_file(const ih_contour_set *set, const char *file, const char *path,
                                     const char *crs_wkt, ih_error *err) {
  FILE *f = fopen(file, "wb");
  if (!f) return ih_fail(err, IH_ERR_IO, "%s: cannot create %s", path, file);
  static const size_t BUF = 1 << 20;
  char *vbuf = malloc(BUF), *buf = malloc(BUF);
  if (!vbuf || !buf) {
    free(vbuf);
    free(buf);
    fclose(f);
    return ih_fail(err, IH_ERR_NOMEM, "no memory");
  }
  setvbuf(f, vbuf, _IOFBF, BUF);
  char crs[128];
  crs_name(crs_wkt, crs, sizeof crs);
  fputs("{\n\"type\": \"FeatureCollection\",\n\"name\": \"contours\",\n", f);
  if (crs[0])
    fprintf(f, "\"crs\": { \"type\": \"name\", \"properties\": { \"name\": \"%s\" } },\n", crs);
  fputs("\"features\": [\n", f);
  for (size_t i = 0; i < set->count; i++) {
    const ih_polyline *l = &set->lines[i];
    char *p = buf;
    p += sprintf(p, "%s{ \"type\": \"Feature\", \"properties\": { \"level\": ", i ? ",\n" : "");
    p = put_num(p, l->level, 1);
    p += sprintf(p, ", \"closed\": %d, \"" IH_CONTOUR_HIGHER_FIELD "\": \"" IH_CONTOUR_HIGHER_RIGHT
                    "\" }, \"geometry\": { \"type\": \"LineString\", \"coordinates\": [ ",
                 l->closed ? 1 : 0);
    for (size_t k = 0; k < l->n; k++) {
      if (p - buf > (ptrdiff_t)(BUF - 128)) {
        fwrite(buf, 1, (size_t)(p - buf), f);
        p = buf;
      }
      if (k) *p++ = ',';
      *p++ = '[';
      p = put_num(p, l->xy[2 * k], 0);
      *p++ = ',';
      p = put_num(p, l->xy[2 * k + 1], 0);
      *p++ = ']';
    }
    p += sprintf(p, " ] } }");
    fwrite(buf, 1, (size_t)(p - buf), f);
  }
  fputs("\n]\n}\n", f);
  int bad = ferror(f);
  bad |= fclose(f) != 0;
  free(vbuf);
  free(buf);
  if (bad) return ih_fail(err, IH_ERR_IO, "%s: writing %s failed (disk full?)", path, file);
  return IH_OK;
}
