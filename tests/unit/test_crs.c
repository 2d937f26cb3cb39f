/* tests/unit/test_crs.c: the CRS of every shared lidar file, read from its header
 * (ih__las_header_parse on the file's bytes, so LAZ files are covered without a LAZ
 * decoder), against ../shared/data/MANIFEST.tsv: the EPSG code and units it states and
 * the latitude/longitude it gives for the data (found there with gdaltransform), which
 * ih_crs_transform_to must reproduce from the header bounds' centre. Then synthetic
 * headers for the precedence rules and the failure cases, and transformations against
 * closed forms (Web Mercator, the UTM central meridian). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "check.h"
#include "unit/test_util.h"
#include "isohyp/crs.h"
#include "lidar/las_internal.h"

#define US_FT (1200.0 / 3937.0)

/* What MANIFEST.tsv says of each file. lat/lon NAN where it gives none. */
typedef struct expect {
  const char *file;
  const char *source;   /* "wkt" / "geotiff" */
  int declared;         /* EPSG code the file states (GeoKey or WKT), 0 none */
  int epsg;             /* the CRS in effect, 0 none */
  int vertical;         /* vertical EPSG, 0 none */
  double unit;          /* horizontal unit in metres */
  double vunit;         /* vertical unit, 0: not stated */
  double lat, lon;      /* where the data lie */
  const char *warning;  /* a word the warnings must contain, NULL: no warnings at all */
} expect;

static const expect files[] = {
    {"lasR_Topography.las", "geotiff", 2949, 2949, 0, 1, 0, 47.61, -70.92, NULL},
    {"lasR_bcts_1.laz", "geotiff", 3005, 3005, 5713, 1, 1, 50.67, -127.63, NULL},
    {"lasR_bcts_2.laz", "geotiff", 3005, 3005, 5713, 1, 1, NAN, NAN, NULL},
    /* WKT with a vertical CRS misplaced inside PROJCS: PROJ recovers the projected part */
    {"laspy_1_4_w_evlr.laz", "wkt", 2903, 2903, 0, US_FT, 0, 35.99, -106.07, "syntax"},
    /* WKT (1.4, WKT bit) wins over GeoKey 32104 + ftUS, and they disagree */
    {"laspy_file_with_both_wkt_and_geotiff_vlrs.las", "wkt", 0, 0, 0, US_FT, 0, 41.45, -97.06,
     "disagree"},
    /* 2991 is metric but the coordinates are feet: the area-of-use check must say so */
    {"laspy_simple.copc.laz", "wkt", 2991, 2991, 6360, 1, US_FT, NAN, NAN, "outside the area"},
    {"lasrs_32-1-472-150-76.laz", "geotiff", 25832, 25832, 5941, 1, 1, 60.62, 5.83, NULL},
    {"lazperf_point10.las", "geotiff", 26910, 26910, 0, 1, 0, 44.06, -123.07, NULL},
    /* GeoKey 32128 (metric) with ProjLinearUnits = ftUS: EPSG:2271 as MANIFEST says */
    {"lazrs_point-version-1-point-wise.las", "geotiff", 32128, 2271, 0, US_FT, 0, 41.16, -75.88,
     "ProjLinearUnitsGeoKey"},
    {"lazrs_point-version-1-point-wise.laz", "geotiff", 32128, 2271, 0, US_FT, 0, 41.16, -75.88,
     "ProjLinearUnitsGeoKey"},
    {"lidR_Megaplot.laz", "geotiff", 26917, 26917, 0, 1, 1, 45.29, -78.64, NULL},
    {"lidR_Topography.laz", "geotiff", 2949, 2949, 0, 1, 0, 47.61, -70.92, NULL},
    /* user-defined GeoTIFF projection: the WKT is used, units international feet */
    {"pdal_autzen_trim.las", "wkt", 0, 0, 0, 0.3048, 0, 44.05, -123.07, "user-defined"},
    {"pdal_autzen_trim.laz", "wkt", 0, 0, 0, 0.3048, 0, 44.05, -123.07, "user-defined"},
    {"pdal_autzen_trim_7.las", "wkt", 0, 0, 0, 0.3048, 0, 44.05, -123.07, NULL},
    {"pdal_las_with_several_extra_byte_bloc.laz", "wkt", 2154, 2154, 0, 1, 0, 46.76, 0.18, NULL},
    /* WKT says geocentric but the coordinates are UTM: the bounds check must say so;
     * "projinfo --identify" finds the WKT to be EPSG:4978 */
    {"pdal_lone-star.copc.laz", "wkt", 0, 4978, 0, 1, 1, NAN, NAN, "geocentric"},
};

static void test_shared_files(const char *shared) {
  for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
    const expect *e = &files[i];
    char path[1024];
    snprintf(path, sizeof path, "%s/data/lidar/%s", shared, e->file);
    uint64_t size;
    uint8_t *b = test_slurp(path, &size);
    CHECK_MSG(b != NULL, "%s unreadable", path);
    if (!b) continue;
    ih_las_header h;
    ih_error err = {0};
    CHECK_MSG(ih__las_header_parse(b, size, path, &h, &err) == IH_OK, "%s", err.message);
    ih_crs *c = NULL;
    char w[8192];
    CHECK(ih_crs_from_las(&h, path, &c, w, sizeof w, &err) == IH_OK);
    CHECK_MSG(c != NULL, "%s: no CRS: %s", e->file, w);
    if (!c) {
      ih__las_header_free(&h);
      free(b);
      continue;
    }
    CHECK_MSG(!strcmp(ih_crs_source_name(ih_crs_get_source(c)), e->source), "%s: source %s",
              e->file, ih_crs_source_name(ih_crs_get_source(c)));
    CHECK_MSG(ih_crs_declared_epsg(c) == e->declared, "%s: declared EPSG %d, expected %d", e->file,
              ih_crs_declared_epsg(c), e->declared);
    if (e->epsg)
      CHECK_MSG(ih_crs_epsg(c) == e->epsg, "%s: EPSG %d, expected %d", e->file, ih_crs_epsg(c),
                e->epsg);
    CHECK_MSG(ih_crs_vertical_epsg(c) == e->vertical, "%s: vertical EPSG %d, expected %d", e->file,
              ih_crs_vertical_epsg(c), e->vertical);
    CHECK_NEAR(ih_crs_unit_to_metre(c), e->unit, 1e-12);
    if (e->vunit > 0) {
      CHECK_NEAR(ih_crs_vertical_unit_to_metre(c), e->vunit, 1e-12);
      CHECK_MSG(ih_crs_vertical_unit_known(c), "%s: vertical unit not known", e->file);
    } else {
      CHECK_MSG(!ih_crs_vertical_unit_known(c), "%s: vertical unit claimed known", e->file);
      CHECK_NEAR(ih_crs_vertical_unit_to_metre(c), ih_crs_unit_to_metre(c), 1e-12);
    }
    if (e->unit == US_FT) CHECK(!strcmp(ih_crs_unit_name(c), "US survey foot"));
    if (e->unit == 0.3048) CHECK(!strcmp(ih_crs_unit_name(c), "foot"));
    if (e->unit == 1) CHECK(!strcmp(ih_crs_unit_name(c), "metre"));
    CHECK(ih_crs_wkt(c) != NULL);
    ih_crs_check_bounds(c, h.min, h.max, path, w, sizeof w);
    if (e->warning) {
      CHECK_MSG(strstr(w, e->warning) != NULL, "%s: warnings lack \"%s\": %s", e->file, e->warning, w);
      CHECK_MSG(strstr(w, path) != NULL, "%s: warnings do not name the file", e->file);
    } else {
      CHECK_MSG(w[0] == '\0', "%s: unexpected warnings: %s", e->file, w);
    }
    if (!isnan(e->lat)) {
      double x = 0.5 * (h.min[0] + h.max[0]), y = 0.5 * (h.min[1] + h.max[1]);
      CHECK_MSG(ih_crs_transform_to(c, "EPSG:4326", &x, &y, 1, &err) == IH_OK, "%s: %s", e->file,
                err.message);
      CHECK_NEAR(y, e->lat, 0.01);
      CHECK_NEAR(x, e->lon, 0.01);
    }
    ih_crs_free(c);
    ih__las_header_free(&h);
    free(b);
  }
}

/* The WKT without an EPSG code of the Autzen files is EPSG:2994 in all but name
 * (MANIFEST: "Oregon Lambert international feet, EPSG:2994-equivalent"): both must put
 * the same points at the same places. */
static void test_autzen_as_2994(const char *shared) {
  char path[1024];
  snprintf(path, sizeof path, "%s/data/lidar/pdal_autzen_trim.las", shared);
  uint64_t size;
  uint8_t *b = test_slurp(path, &size);
  CHECK(b != NULL);
  if (!b) return;
  ih_las_header h;
  ih_error err = {0};
  ih_crs *c = NULL, *ref = NULL;
  CHECK(ih__las_header_parse(b, size, path, &h, &err) == IH_OK);
  CHECK(ih_crs_from_las(&h, path, &c, NULL, 0, &err) == IH_OK && c);
  CHECK(ih_crs_from_user_string("EPSG:2994", &ref, &err) == IH_OK);
  if (c && ref) {
    double x[2] = {h.min[0], h.max[0]}, y[2] = {h.min[1], h.max[1]};
    double x2[2] = {h.min[0], h.max[0]}, y2[2] = {h.min[1], h.max[1]};
    CHECK(ih_crs_transform_to(c, "EPSG:32610", x, y, 2, &err) == IH_OK);
    CHECK(ih_crs_transform_to(ref, "EPSG:32610", x2, y2, 2, &err) == IH_OK);
    for (int i = 0; i < 2; i++) {
      CHECK_NEAR(x[i], x2[i], 0.01);
      CHECK_NEAR(y[i], y2[i], 0.01);
    }
  }
  ih_crs_free(c);
  ih_crs_free(ref);
  ih__las_header_free(&h);
  free(b);
}

/* ---- synthetic headers ---- */

typedef struct synth {
  ih_las_header h;
  ih_vlr v[6];
  uint8_t keys[8 + 8 * 16], dbl[64], ascii[128];
  char wkt[4096];
} synth;

static void synth_init(synth *s, int minor, int wkt_bit) {
  memset(s, 0, sizeof *s);
  s->h.version_major = 1;
  s->h.version_minor = (uint8_t)minor;
  s->h.global_encoding = wkt_bit ? 0x10 : 0;
  s->h.vlrs = s->v;
  for (int i = 0; i < 3; i++) {
    s->h.scale[i] = 0.01;
    s->h.min[i] = 0;
    s->h.max[i] = 1;
  }
}

static void put16(uint8_t *p, unsigned v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}

/* A GeoKeyDirectory of n (id, value) SHORT keys; declared may exceed n (corrupt). */
static void synth_keys(synth *s, const unsigned (*kv)[2], int n, int declared) {
  put16(s->keys, 1), put16(s->keys + 2, 1), put16(s->keys + 4, 0), put16(s->keys + 6, (unsigned)declared);
  for (int i = 0; i < n; i++) {
    uint8_t *e = s->keys + 8 + 8 * i;
    put16(e, kv[i][0]), put16(e + 2, 0), put16(e + 4, 1), put16(e + 6, kv[i][1]);
  }
  ih_vlr *v = &s->v[s->h.vlr_count++];
  snprintf(v->user_id, sizeof v->user_id, "LASF_Projection");
  v->record_id = 34735;
  v->data = s->keys;
  v->length = 8 + 8 * (uint64_t)n;
}

static void synth_wkt(synth *s, const char *def) {
  ih_crs *c;
  ih_error err;
  if (ih_crs_from_user_string(def, &c, &err) != IH_OK) {
    CHECK_MSG(0, "%s: %s", def, err.message);
    return;
  }
  snprintf(s->wkt, sizeof s->wkt, "%s", ih_crs_wkt(c));
  ih_crs_free(c);
  ih_vlr *v = &s->v[s->h.vlr_count++];
  snprintf(v->user_id, sizeof v->user_id, "LASF_Projection");
  v->record_id = 2112;
  v->data = (const uint8_t *)s->wkt;
  v->length = strlen(s->wkt) + 1;
}

static ih_crs *synth_crs(synth *s, char *w, size_t wn) {
  ih_crs *c = NULL;
  ih_error err = {0};
  CHECK(ih_crs_from_las(&s->h, "synthetic.las", &c, w, wn, &err) == IH_OK);
  return c;
}

static void test_synthetic(void) {
  synth *s = malloc(sizeof *s);
  char w[4096];
  ih_crs *c;

  /* no CRS at all */
  synth_init(s, 2, 0);
  c = synth_crs(s, w, sizeof w);
  CHECK(c == NULL);
  CHECK(strstr(w, "synthetic.las") && strstr(w, "no coordinate reference system"));

  /* 1.2 with both: GeoTIFF wins, disagreement reported */
  static const unsigned k25832[][2] = {{1024, 1}, {3072, 25832}, {3076, 9001}};
  synth_init(s, 2, 0);
  synth_keys(s, k25832, 3, 3);
  synth_wkt(s, "EPSG:2154");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 25832 && ih_crs_get_source(c) == IH_CRS_SOURCE_GEOTIFF);
  CHECK(strstr(w, "disagree") && strstr(w, "EPSG:2154") && strstr(w, "EPSG:25832"));
  ih_crs_free(c);

  /* 1.4 without the WKT bit: GeoTIFF wins */
  synth_init(s, 4, 0);
  synth_keys(s, k25832, 3, 3);
  synth_wkt(s, "EPSG:2154");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 25832 && ih_crs_get_source(c) == IH_CRS_SOURCE_GEOTIFF);
  CHECK(strstr(w, "disagree") != NULL);
  ih_crs_free(c);

  /* 1.4 with the WKT bit: WKT wins */
  synth_init(s, 4, 1);
  synth_keys(s, k25832, 3, 3);
  synth_wkt(s, "EPSG:2154");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 2154 && ih_crs_get_source(c) == IH_CRS_SOURCE_WKT);
  CHECK(strstr(w, "disagree") != NULL);
  ih_crs_free(c);

  /* both the same: no warning */
  synth_init(s, 4, 1);
  synth_keys(s, k25832, 3, 3);
  synth_wkt(s, "EPSG:25832");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 25832 && w[0] == '\0');
  ih_crs_free(c);

  /* same EPSG code, different units key: a disagreement on units */
  static const unsigned k25832ft[][2] = {{1024, 1}, {3072, 25832}, {3076, 9002}};
  synth_init(s, 2, 0);
  synth_keys(s, k25832ft, 3, 3);
  synth_wkt(s, "EPSG:25832");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && fabs(ih_crs_unit_to_metre(c) - 0.3048) < 1e-12);
  CHECK(strstr(w, "ProjLinearUnitsGeoKey") && strstr(w, "disagree"));
  ih_crs_free(c);

  /* geographic key */
  static const unsigned k4326[][2] = {{1024, 2}, {2048, 4326}};
  synth_init(s, 2, 0);
  synth_keys(s, k4326, 2, 2);
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_is_geographic(c) && ih_crs_epsg(c) == 4326 && ih_crs_unit_to_metre(c) == 0);
  if (c) {
    double mn[3] = {480000, 6600000, 0}, mx[3] = {481000, 6601000, 10};
    w[0] = '\0';
    CHECK(ih_crs_check_bounds(c, mn, mx, "synthetic.las", w, sizeof w) == 1);
    CHECK(strstr(w, "not longitudes and latitudes") != NULL);
    double mn2[3] = {5.9, 45.8, 0}, mx2[3] = {6.0, 45.9, 10};
    w[0] = '\0';
    CHECK(ih_crs_check_bounds(c, mn2, mx2, "synthetic.las", w, sizeof w) == 0 && w[0] == '\0');
  }
  ih_crs_free(c);

  /* vertical CRS with a units key that contradicts it */
  static const unsigned kvert[][2] = {{1024, 1}, {3072, 26910}, {4096, 5703}, {4099, 9003}};
  synth_init(s, 2, 0);
  synth_keys(s, kvert, 4, 4);
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 26910 && ih_crs_unit_to_metre(c) == 1);
  CHECK(c && fabs(ih_crs_vertical_unit_to_metre(c) - US_FT) < 1e-12 && ih_crs_vertical_unit_known(c));
  CHECK(strstr(w, "VerticalUnitsGeoKey") != NULL);
  ih_crs_free(c);

  /* user-defined projection, no WKT: a name and units, no definition */
  static const unsigned kud[][2] = {{1024, 1}, {3072, 32767}, {3076, 9002}};
  synth_init(s, 2, 0);
  synth_keys(s, kud, 3, 3);
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 0 && ih_crs_wkt(c) == NULL && fabs(ih_crs_unit_to_metre(c) - 0.3048) < 1e-12);
  CHECK(strstr(w, "user-defined") && strstr(w, "--crs"));
  if (c) {
    double x = 1, y = 2;
    ih_error err = {0};
    CHECK(ih_crs_transform_to(c, "EPSG:4326", &x, &y, 1, &err) == IH_ERR_CRS);
  }
  ih_crs_free(c);

  /* a GeoKey directory that claims more keys than it holds; an unknown EPSG code */
  synth_init(s, 2, 0);
  synth_keys(s, k25832, 3, 200);
  c = synth_crs(s, w, sizeof w);
  CHECK(c == NULL && strstr(w, "GeoKeyDirectory"));
  static const unsigned kbad[][2] = {{1024, 1}, {3072, 1}};
  synth_init(s, 2, 0);
  synth_keys(s, kbad, 2, 2);
  c = synth_crs(s, w, sizeof w);
  CHECK(c == NULL && strstr(w, "ProjectedCSTypeGeoKey 1"));
  /* ... but a usable WKT next to them is taken */
  synth_init(s, 2, 0);
  synth_keys(s, kbad, 2, 2);
  synth_wkt(s, "EPSG:2056");
  c = synth_crs(s, w, sizeof w);
  CHECK(c && ih_crs_epsg(c) == 2056 && strstr(w, "instead"));
  ih_crs_free(c);

  /* unreadable WKT */
  synth_init(s, 4, 1);
  snprintf(s->wkt, sizeof s->wkt, "PROJCS[\"broken\",GEOGCS[");
  s->v[0] = (ih_vlr){.record_id = 2112, .data = (const uint8_t *)s->wkt, .length = strlen(s->wkt)};
  snprintf(s->v[0].user_id, sizeof s->v[0].user_id, "LASF_Projection");
  s->h.vlr_count = 1;
  c = synth_crs(s, w, sizeof w);
  CHECK(c == NULL && strstr(w, "not a CRS PROJ can read"));
  free(s);
}

static void test_user_strings(void) {
  ih_crs *c;
  ih_error err = {0};
  CHECK(ih_crs_from_user_string("EPSG:2154", &c, &err) == IH_OK);
  CHECK(ih_crs_epsg(c) == 2154 && ih_crs_get_kind(c) == IH_CRS_KIND_PROJECTED &&
        ih_crs_unit_to_metre(c) == 1 && ih_crs_get_source(c) == IH_CRS_SOURCE_USER);
  ih_crs *d;
  CHECK(ih_crs_from_user_string("2154", &d, &err) == IH_OK);
  CHECK(ih_crs_equivalent(c, d));
  ih_crs_free(d);
  CHECK(ih_crs_from_user_string("EPSG:25832", &d, &err) == IH_OK);
  CHECK(!ih_crs_equivalent(c, d));
  CHECK(!ih_crs_equivalent(c, NULL) && ih_crs_equivalent(NULL, NULL));
  ih_crs_free(d);
  /* EPSG:2271 is EPSG:32128 in US feet: same projection, different unit: not equivalent */
  ih_crs *a, *b;
  CHECK(ih_crs_from_user_string("EPSG:2271", &a, &err) == IH_OK);
  CHECK(ih_crs_from_user_string("EPSG:32128", &b, &err) == IH_OK);
  CHECK(fabs(ih_crs_unit_to_metre(a) - US_FT) < 1e-15 && ih_crs_unit_to_metre(b) == 1);
  CHECK(!ih_crs_equivalent(a, b));
  ih_crs_free(a);
  ih_crs_free(b);
  /* the same CRS as a PROJ string (no EPSG code): PROJ finds them equivalent */
  CHECK(ih_crs_from_user_string("+proj=utm +zone=32 +ellps=GRS80 +units=m +no_defs +type=crs", &a,
                                &err) == IH_OK);
  CHECK(ih_crs_from_user_string("+proj=utm +zone=32 +ellps=GRS80 +units=m +no_defs +type=crs", &b,
                                &err) == IH_OK);
  CHECK(ih_crs_equivalent(a, b));
  ih_crs_free(b);
  CHECK(ih_crs_from_user_string("+proj=utm +zone=33 +ellps=GRS80 +units=m +no_defs +type=crs", &b,
                                &err) == IH_OK);
  CHECK(!ih_crs_equivalent(a, b));
  ih_crs_free(a);
  ih_crs_free(b);
  /* compound */
  CHECK(ih_crs_from_user_string("EPSG:2154+5720", &a, &err) == IH_OK);
  CHECK(ih_crs_epsg(a) == 2154 && ih_crs_vertical_epsg(a) == 5720 && ih_crs_vertical_unit_known(a));
  ih_crs_free(a);
  /* geographic */
  CHECK(ih_crs_from_user_string("EPSG:4326", &a, &err) == IH_OK);
  CHECK(ih_crs_is_geographic(a) && !strcmp(ih_crs_unit_name(a), "degree"));
  ih_crs_free(a);
  /* not CRSs */
  CHECK(ih_crs_from_user_string("EPSG:99999", &a, &err) == IH_ERR_CRS && a == NULL);
  CHECK(strstr(err.message, "EPSG:99999") != NULL);
  CHECK(ih_crs_from_user_string("nonsense", &a, &err) == IH_ERR_CRS);
  CHECK(ih_crs_from_user_string("EPSG:6326", &a, &err) == IH_ERR_CRS); /* a datum */
  CHECK(ih_crs_from_user_string("", &a, &err) == IH_ERR_ARG);
  ih_crs_free(c);
}

static void test_transforms(void) {
  ih_crs *geo, *merc, *utm;
  ih_error err = {0};
  CHECK(ih_crs_from_user_string("EPSG:4326", &geo, &err) == IH_OK);
  CHECK(ih_crs_from_user_string("EPSG:3857", &merc, &err) == IH_OK);
  CHECK(ih_crs_from_user_string("EPSG:25832", &utm, &err) == IH_OK);
  /* Web Mercator closed form: x = R·λ, y = R·ln tan(π/4 + φ/2), R = 6378137 m; the
   * input is lon/lat although EPSG:4326 says lat/lon (axis order normalised) */
  const double R = 6378137.0, d2r = IH_PI / 180;
  double lon[3] = {10, -123.07, 0.18}, lat[3] = {50, 44.05, 46.76};
  double x[3], y[3];
  memcpy(x, lon, sizeof x);
  memcpy(y, lat, sizeof y);
  ih_crs_transformer *t;
  CHECK(ih_crs_transformer_new(geo, merc, &t, &err) == IH_OK);
  CHECK(ih_crs_transformer_apply(t, x, y, 3, &err) == IH_OK);
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(x[i], R * lon[i] * d2r, 1e-6);
    CHECK_NEAR(y[i], R * log(tan(IH_PI / 4 + lat[i] * d2r / 2)), 1e-6);
  }
  ih_crs_transformer_free(t);
  /* UTM 32N: the central meridian 9°E at the equator is (500000, 0) */
  double ux = 500000, uy = 0;
  CHECK(ih_crs_transform_to(utm, "EPSG:4326", &ux, &uy, 1, &err) == IH_OK);
  CHECK_NEAR(ux, 9.0, 1e-9);
  CHECK_NEAR(uy, 0.0, 1e-9);
  /* and back */
  CHECK(ih_crs_transform_to(geo, "EPSG:25832", &ux, &uy, 1, &err) == IH_OK);
  CHECK_NEAR(ux, 500000, 1e-6);
  CHECK_NEAR(uy, 0, 1e-6);
  /* a point PROJ cannot transform (latitude 100) */
  double bx = 0, by = 100;
  CHECK(ih_crs_transform_to(geo, "EPSG:3857", &bx, &by, 1, &err) == IH_ERR_CRS);
  CHECK(ih_crs_transform_to(geo, "EPSG:99999", &bx, &by, 1, &err) == IH_ERR_CRS);
  ih_crs_free(geo);
  ih_crs_free(merc);
  ih_crs_free(utm);
}

int main(void) {
  const char *shared = check_shared();
  test_shared_files(shared);
  test_autzen_as_2994(shared);
  test_synthetic();
  test_user_strings();
  test_transforms();
  return check_summary();
}
