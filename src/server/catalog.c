/* src/server/catalog.c: the inputs of `isohyp serve` (see catalog.h): recognising files,
 * reading their headers and CRSs, boundaries and test tiles in EPSG:4326, and their JSON. */
#define _DEFAULT_SOURCE
#include "server/catalog.h"

#include <dirent.h>
#include <errno.h>
#include <gdal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "base/ih_base.h"
#include "isohyp/las.h"
#include "server/json.h"

#define DENSIFY 16 /* points a side of a reprojected rectangle */

void catalog_init(serve_catalog *c) {
  memset(c, 0, sizeof *c);
  pthread_mutex_init(&c->lock, NULL);
}

static void input_free(serve_input *in) {
  free(in->path);
  free(in->name);
  ih_crs_free(in->crs);
  free(in->boundary);
}

void catalog_free(serve_catalog *c) {
  for (size_t i = 0; i < c->n; i++) input_free(&c->in[i]);
  free(c->in);
  pthread_mutex_destroy(&c->lock);
  memset(c, 0, sizeof *c);
}

static void append_warning(serve_input *in, const char *text) {
  size_t l = strlen(in->warnings);
  if (l + 2 < sizeof in->warnings)
    snprintf(in->warnings + l, sizeof in->warnings - l, "%s%s", l ? "\n" : "", text);
}

/* The rectangle [x0,x1] x [y0,y1] as a closed ring of 4*DENSIFY+1 points. */
static void densify(double x0, double y0, double x1, double y1, double *x, double *y) {
  int k = 0;
  for (int s = 0; s < 4; s++)
    for (int t = 0; t < DENSIFY; t++, k++) {
      double f = (double)t / DENSIFY;
      switch (s) {
        case 0: x[k] = x0 + f * (x1 - x0), y[k] = y0; break;      /* south, eastwards */
        case 1: x[k] = x1, y[k] = y0 + f * (y1 - y0); break;      /* east, northwards */
        case 2: x[k] = x1 - f * (x1 - x0), y[k] = y1; break;      /* north, westwards */
        default: x[k] = x0, y[k] = y1 - f * (y1 - y0); break;     /* west, southwards */
      }
    }
  x[k] = x[0], y[k] = y[0];
}

/* Reproject a ring to lon/lat; 0 when every point came out as a longitude and latitude. */
static int ring_to_lonlat(const ih_crs *crs, double *x, double *y, size_t n, char *why,
                          size_t why_size) {
  ih_error err = {0};
  if (!crs) {
    snprintf(why, why_size, "the file has no CRS: set its EPSG code");
    return -1;
  }
  if (!ih_crs_wkt(crs)) {
    snprintf(why, why_size, "the file's CRS (%s) has no PROJ definition: set its EPSG code",
             ih_crs_name(crs));
    return -1;
  }
  if (ih_crs_transform_to(crs, "EPSG:4326", x, y, n, &err)) {
    snprintf(why, why_size, "reprojecting the bounds to EPSG:4326 failed: %.180s", err.message);
    return -1;
  }
  for (size_t k = 0; k < n; k++)
    if (!isfinite(x[k]) || !isfinite(y[k]) || fabs(x[k]) > 180 || fabs(y[k]) > 90) {
      snprintf(why, why_size, "the bounds do not reproject to longitudes and latitudes: "
                              "the CRS is probably wrong");
      return -1;
    }
  return 0;
}

static void ring_json(json_w *w, const double *x, const double *y, size_t n) {
  json_w_array(w);
  for (size_t k = 0; k < n; k++) {
    json_w_array(w);
    json_w_fixed(w, x[k], 7);
    json_w_fixed(w, y[k], 7);
    json_w_array_end(w);
  }
  json_w_array_end(w);
}

/* The input's boundary polygon in EPSG:4326 (in->boundary) or the reason why not. */
static void make_boundary(serve_input *in) {
  free(in->boundary);
  in->boundary = NULL;
  in->note[0] = '\0';
  double x[4 * DENSIFY + 1], y[4 * DENSIFY + 1];
  size_t n = 4 * DENSIFY + 1;
  densify(in->min[0], in->min[1], in->max[0], in->max[1], x, y);
  if (ring_to_lonlat(in->crs, x, y, n, in->note, sizeof in->note)) return;
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "type", "Polygon");
  json_w_key(&w, "coordinates");
  json_w_array(&w);
  ring_json(&w, x, y, n);
  json_w_array_end(&w);
  json_w_object_end(&w);
  in->boundary = json_w_take(&w, NULL);
}

/* Tile sizes: about SERVE_TILE_METRES a side. */
static void make_tiles(serve_input *in) {
  double u = in->crs ? ih_crs_unit_to_metre(in->crs) : 1;
  if (in->kind == SERVE_DEM) {
    double px = in->gt[1];
    if (in->crs && ih_crs_is_geographic(in->crs)) {
      double lat = 0.5 * (in->min[1] + in->max[1]);
      px *= IH_METRES_PER_DEGREE * cos(lat * IH_DEG_TO_RAD);
    } else if (u > 0) {
      px *= u;
    }
    int t = px > 0 ? (int)lround(SERVE_TILE_METRES / px) : 256;
    if (t < 32) t = 32;
    if (t > 2048) t = 2048;
    in->tile_px = t;
    in->tile_size = t * in->gt[1];
    in->tiles_x = (in->width + t - 1) / t;
    in->tiles_y = (in->height + t - 1) / t;
  } else {
    double s = SERVE_TILE_METRES / (u > 0 ? u : 1);
    if (in->crs && ih_crs_is_geographic(in->crs)) s = SERVE_TILE_METRES / IH_METRES_PER_DEGREE;
    in->tile_size = s;
    double w = in->max[0] - in->min[0], h = in->max[1] - in->min[1];
    in->tiles_x = isfinite(w) && w > 0 ? (int)fmin(ceil(w / s), 10000) : 1;
    in->tiles_y = isfinite(h) && h > 0 ? (int)fmin(ceil(h / s), 10000) : 1;
    if (in->tiles_x < 1) in->tiles_x = 1;
    if (in->tiles_y < 1) in->tiles_y = 1;
  }
}

static ih_status read_lidar(serve_input *in, ih_error *err) {
  ih_las_reader *r;
  ih_las_open_options lo = {.threads = 1};
  if (ih_las_open(in->path, &lo, &r, err)) return err->code;
  const ih_las_header *h = ih_las_get_header(r);
  in->points = h->point_count;
  memcpy(in->min, h->min, sizeof in->min);
  memcpy(in->max, h->max, sizeof in->max);
  char warn[SERVE_WARN_MAX] = "";
  ih_status st = ih_crs_from_las(h, in->path, &in->crs, warn, sizeof warn, err);
  if (st == IH_OK) {
    if (in->crs) ih_crs_check_bounds(in->crs, h->min, h->max, in->path, warn, sizeof warn);
    snprintf(in->warnings, sizeof in->warnings, "%s", warn);
  }
  ih_las_close(r);
  return st;
}

static ih_status read_dem(serve_input *in, ih_error *err) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpenEx(in->path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_FORMAT, "%s: neither a LAS/LAZ file nor a raster GDAL reads",
                          in->path);
  ih_status st = IH_OK;
  in->width = GDALGetRasterXSize(ds);
  in->height = GDALGetRasterYSize(ds);
  if (GDALGetRasterCount(ds) < 1 || in->width < 2 || in->height < 2) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: a DEM needs one band of at least 2 x 2 pixels", in->path);
  } else if (GDALGetGeoTransform(ds, in->gt) != CE_None || in->gt[2] != 0 || in->gt[4] != 0 ||
             !(in->gt[1] > 0) || !(in->gt[5] < 0)) {
    st = ih_fail(err, IH_ERR_UNSUPPORTED,
                 "%s: a DEM needs a north-up geotransform without rotation", in->path);
  } else {
    in->min[0] = in->gt[0];
    in->max[0] = in->gt[0] + in->width * in->gt[1];
    in->max[1] = in->gt[3];
    in->min[1] = in->gt[3] + in->height * in->gt[5];
    double mm[2]; /* the heights, approximately (overviews or a sample): for cost.h */
    if (GDALComputeRasterMinMax(GDALGetRasterBand(ds, 1), TRUE, mm) == CE_None &&
        isfinite(mm[0]) && isfinite(mm[1]))
      in->min[2] = mm[0], in->max[2] = mm[1];
    const char *wkt = GDALGetProjectionRef(ds);
    if (wkt && *wkt) {
      ih_error e2 = {0};
      if (ih_crs_from_user_string(wkt, &in->crs, &e2)) {
        char line[1200];
        snprintf(line, sizeof line, "%s: the raster's CRS is not usable: %s", in->path, e2.message);
        append_warning(in, line);
        in->crs = NULL;
      }
    } else {
      char line[1200];
      snprintf(line, sizeof line, "%s: the raster has no CRS.", in->path);
      append_warning(in, line);
    }
  }
  GDALClose(ds);
  return st;
}

/* Lidar files start with "LASF"; anything else is tried as a raster. */
static int is_lidar(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  char sig[4] = {0};
  size_t got = fread(sig, 1, 4, f);
  fclose(f);
  return got == 4 && !memcmp(sig, "LASF", 4);
}

static ih_status add_file(serve_catalog *c, const char *path, ih_error *err) {
  struct stat sb;
  if (stat(path, &sb)) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  if (!S_ISREG(sb.st_mode)) return ih_fail(err, IH_ERR_IO, "%s: not a regular file", path);
  FILE *f = fopen(path, "rb");
  if (!f) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  fclose(f);
  if (c->n == c->cap) {
    size_t cap = c->cap ? 2 * c->cap : 16;
    serve_input *ni = realloc(c->in, cap * sizeof *ni);
    if (!ni) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    c->in = ni;
    c->cap = cap;
  }
  serve_input *in = &c->in[c->n];
  memset(in, 0, sizeof *in);
  in->path = strdup(path);
  const char *slash = strrchr(path, '/');
  in->name = strdup(slash ? slash + 1 : path);
  if (!in->path || !in->name) {
    input_free(in);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  in->size = (uint64_t)sb.st_size;
  in->kind = is_lidar(path) ? SERVE_LIDAR : SERVE_DEM;
  ih_status st = in->kind == SERVE_LIDAR ? read_lidar(in, err) : read_dem(in, err);
  if (st) {
    input_free(in);
    return st;
  }
  make_tiles(in);
  make_boundary(in);
  c->n++;
  return IH_OK;
}

static int wanted_name(const char *name) {
  static const char *const ext[] = {".las", ".laz", ".tif", ".tiff"};
  size_t n = strlen(name);
  if (name[0] == '.') return 0;
  for (size_t k = 0; k < sizeof ext / sizeof *ext; k++) {
    size_t e = strlen(ext[k]);
    if (n > e && !strcasecmp(name + n - e, ext[k])) return 1;
  }
  return 0;
}

static int cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

ih_status catalog_add_path(serve_catalog *c, const char *path, ih_error *err) {
  struct stat sb;
  if (stat(path, &sb)) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  if (!S_ISDIR(sb.st_mode)) return add_file(c, path, err);
  DIR *d = opendir(path);
  if (!d) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  char **names = NULL;
  size_t n = 0, cap = 0;
  ih_status st = IH_OK;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (!wanted_name(e->d_name)) continue;
    if (n == cap) {
      cap = cap ? 2 * cap : 32;
      char **nn = realloc(names, cap * sizeof *nn);
      if (!nn) {
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        break;
      }
      names = nn;
    }
    size_t len = strlen(path) + strlen(e->d_name) + 2;
    if (!(names[n] = malloc(len))) {
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      break;
    }
    snprintf(names[n], len, "%s%s%s", path, path[strlen(path) - 1] == '/' ? "" : "/", e->d_name);
    n++;
  }
  closedir(d);
  if (st == IH_OK && n == 0)
    st = ih_fail(err, IH_ERR_EMPTY, "%s: no .las, .laz, .tif or .tiff files in this folder", path);
  if (st == IH_OK) qsort(names, n, sizeof *names, cmp_str);
  for (size_t i = 0; i < n; i++) {
    if (st == IH_OK) {
      /* a file whose format we do not read is skipped with the catalog's other warnings */
      st = add_file(c, names[i], err);
    }
    free(names[i]);
  }
  free(names);
  return st;
}

static void warnings_json(json_w *w, const char *text) {
  json_w_array(w);
  while (*text) {
    const char *e = strchr(text, '\n');
    size_t len = e ? (size_t)(e - text) : strlen(text);
    json_w_string_n(w, text, len);
    text += len + (e ? 1 : 0);
  }
  json_w_array_end(w);
}

static void file_json(json_w *w, const serve_input *in, size_t id) {
  json_w_object(w);
  json_w_kv_int(w, "id", (long long)id);
  json_w_kv_str(w, "name", in->name);
  json_w_kv_str(w, "kind", in->kind == SERVE_LIDAR ? "lidar" : "dem");
  json_w_kv_int(w, "size", (long long)in->size);
  json_w_key(w, "points");
  if (in->kind == SERVE_LIDAR)
    json_w_int(w, (long long)in->points);
  else
    json_w_null(w);
  if (in->kind == SERVE_DEM) {
    json_w_kv_int(w, "width", in->width);
    json_w_kv_int(w, "height", in->height);
    json_w_key(w, "pixel");
    json_w_array(w);
    json_w_number(w, in->gt[1]);
    json_w_number(w, -in->gt[5]);
    json_w_array_end(w);
  }
  json_w_key(w, "crs");
  if (in->crs) {
    json_w_object(w);
    json_w_key(w, "epsg");
    if (ih_crs_epsg(in->crs))
      json_w_int(w, ih_crs_epsg(in->crs));
    else
      json_w_null(w);
    json_w_kv_str(w, "name", ih_crs_name(in->crs));
    json_w_kv_str(w, "units", ih_crs_unit_name(in->crs));
    json_w_key(w, "source");
    json_w_string(w, in->crs_from_user ? "user" : in->kind == SERVE_DEM ? "raster"
                                                  : ih_crs_source_name(ih_crs_get_source(in->crs)));
    char d[600];
    ih_crs_describe(in->crs, d, sizeof d);
    json_w_kv_str(w, "description", d);
    json_w_object_end(w);
  } else {
    json_w_null(w);
  }
  json_w_kv_bool(w, "crs_missing", in->crs == NULL || ih_crs_wkt(in->crs) == NULL);
  json_w_key(w, "warnings");
  warnings_json(w, in->warnings);
  json_w_key(w, "bounds");
  json_w_object(w);
  json_w_key(w, "min");
  json_w_array(w);
  for (int k = 0; k < 3; k++) /* a header's bounds: NaN there is the file's, not a value */
    isfinite(in->min[k]) ? json_w_number(w, in->min[k]) : json_w_null(w);
  json_w_array_end(w);
  json_w_key(w, "max");
  json_w_array(w);
  for (int k = 0; k < 3; k++)
    isfinite(in->max[k]) ? json_w_number(w, in->max[k]) : json_w_null(w);
  json_w_array_end(w);
  json_w_kv_str(w, "from", in->kind == SERVE_LIDAR ? "header" : "raster extent");
  json_w_object_end(w);
  json_w_key(w, "boundary");
  if (in->boundary)
    json_w_raw(w, in->boundary, strlen(in->boundary));
  else
    json_w_null(w);
  if (in->note[0]) {
    json_w_kv_str(w, "boundary_note", in->note);
  }
  json_w_key(w, "tiles");
  json_w_object(w);
  json_w_kv_int(w, "nx", in->tiles_x);
  json_w_kv_int(w, "ny", in->tiles_y);
  json_w_kv_num(w, "size", in->tile_size);
  json_w_object_end(w);
  /* What the preview can do with this input now. */
  json_w_kv_bool(w, "preview", in->crs && ih_crs_wkt(in->crs) && !(in->kind == SERVE_LIDAR && ih_crs_is_geographic(in->crs)));
  json_w_key(w, "preview_note");
  if (!in->crs || !ih_crs_wkt(in->crs))
    json_w_string(w, "set the file's CRS first");
  else
    json_w_null(w);
  json_w_object_end(w);
}

char *catalog_files_json(serve_catalog *c) {
  json_w w;
  json_w_init(&w);
  pthread_mutex_lock(&c->lock);
  json_w_object(&w);
  json_w_key(&w, "files");
  json_w_array(&w);
  for (size_t i = 0; i < c->n; i++) file_json(&w, &c->in[i], i);
  json_w_array_end(&w);
  json_w_object_end(&w);
  pthread_mutex_unlock(&c->lock);
  return json_w_take(&w, NULL);
}

char *catalog_file_json(serve_catalog *c, size_t id) {
  if (id >= c->n) return NULL;
  json_w w;
  json_w_init(&w);
  pthread_mutex_lock(&c->lock);
  file_json(&w, &c->in[id], id);
  pthread_mutex_unlock(&c->lock);
  return json_w_take(&w, NULL);
}

ih_status catalog_set_crs(serve_catalog *c, size_t id, int epsg, ih_error *err) {
  if (id >= c->n) return ih_fail(err, IH_ERR_ARG, "no file with id %zu", id);
  char def[32];
  snprintf(def, sizeof def, "EPSG:%d", epsg);
  ih_crs *crs;
  ih_status st = ih_crs_from_user_string(def, &crs, err);
  if (st) return st;
  ih_crs_kind k = ih_crs_get_kind(crs);
  if (k != IH_CRS_KIND_PROJECTED && k != IH_CRS_KIND_GEOGRAPHIC) {
    ih_crs_free(crs);
    return ih_fail(err, IH_ERR_CRS, "%s is neither a projected nor a geographic CRS", def);
  }
  pthread_mutex_lock(&c->lock);
  serve_input *in = &c->in[id];
  ih_crs_free(in->crs);
  in->crs = crs;
  in->crs_from_user = 1;
  in->warnings[0] = '\0';
  if (in->kind == SERVE_LIDAR)
    ih_crs_check_bounds(crs, in->min, in->max, in->path, in->warnings, sizeof in->warnings);
  make_tiles(in);
  make_boundary(in);
  pthread_mutex_unlock(&c->lock);
  return IH_OK;
}

void catalog_tile_extent(const serve_snapshot *s, int i, int j, double ext[4]) {
  if (s->kind == SERVE_DEM) {
    int c0 = i * s->tile_px, c1 = c0 + s->tile_px, r0 = j * s->tile_px, r1 = r0 + s->tile_px;
    if (c1 > s->width) c1 = s->width;
    if (r1 > s->height) r1 = s->height;
    ext[0] = s->gt[0] + c0 * s->gt[1];
    ext[2] = s->gt[0] + c1 * s->gt[1];
    ext[3] = s->gt[3] + r0 * s->gt[5];
    ext[1] = s->gt[3] + r1 * s->gt[5];
  } else {
    ext[0] = s->min[0] + i * s->tile_size;
    ext[2] = fmin(ext[0] + s->tile_size, s->max[0]);
    ext[3] = s->max[1] - j * s->tile_size;
    ext[1] = fmax(ext[3] - s->tile_size, s->min[1]);
  }
}

ih_status catalog_snapshot(serve_catalog *c, size_t id, serve_snapshot *s, ih_error *err) {
  memset(s, 0, sizeof *s);
  if (id >= c->n) return ih_fail(err, IH_ERR_ARG, "no file with id %zu", id);
  pthread_mutex_lock(&c->lock);
  const serve_input *in = &c->in[id];
  s->path = strdup(in->path);
  s->name = strdup(in->name);
  s->kind = in->kind;
  s->width = in->width, s->height = in->height;
  memcpy(s->gt, in->gt, sizeof s->gt);
  memcpy(s->min, in->min, sizeof s->min);
  memcpy(s->max, in->max, sizeof s->max);
  if (in->crs && ih_crs_wkt(in->crs)) {
    s->crs_wkt = strdup(ih_crs_wkt(in->crs));
    s->unit_to_metre = ih_crs_unit_to_metre(in->crs);
    s->crs_from_user = in->crs_from_user;
  }
  s->tile_px = in->tile_px, s->tiles_x = in->tiles_x, s->tiles_y = in->tiles_y;
  s->tile_size = in->tile_size;
  int has_crs = in->crs && ih_crs_wkt(in->crs);
  pthread_mutex_unlock(&c->lock);
  if (!s->path || !s->name || (has_crs && !s->crs_wkt)) {
    catalog_snapshot_free(s);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  return IH_OK;
}

void catalog_snapshot_free(serve_snapshot *s) {
  free(s->path);
  free(s->name);
  free(s->crs_wkt);
  memset(s, 0, sizeof *s);
}

ih_status catalog_tiles_json(serve_catalog *c, size_t id, char **out, ih_error *err) {
  *out = NULL;
  serve_snapshot s;
  ih_status st = catalog_snapshot(c, id, &s, err);
  if (st) return st;
  if (!s.crs_wkt) {
    st = ih_fail(err, IH_ERR_CRS, "%s has no usable CRS: set its EPSG code first", s.name);
    catalog_snapshot_free(&s);
    return st;
  }
  ih_crs *crs;
  if ((st = ih_crs_from_user_string(s.crs_wkt, &crs, err))) {
    catalog_snapshot_free(&s);
    return st;
  }
  size_t ntiles = (size_t)s.tiles_x * (size_t)s.tiles_y;
  if (ntiles > 10000) {
    st = ih_fail(err, IH_ERR_UNSUPPORTED, "%s has %zu tiles, more than the 10000 shown", s.name,
                 ntiles);
    ih_crs_free(crs);
    catalog_snapshot_free(&s);
    return st;
  }
  const size_t per = 4 * 4 + 1; /* 4 points a side */
  double *x = malloc(ntiles * per * sizeof *x), *y = malloc(ntiles * per * sizeof *y);
  if (!x || !y) {
    free(x), free(y), ih_crs_free(crs), catalog_snapshot_free(&s);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  for (int j = 0; j < s.tiles_y; j++)
    for (int i = 0; i < s.tiles_x; i++) {
      double e[4];
      catalog_tile_extent(&s, i, j, e);
      size_t base = ((size_t)j * s.tiles_x + i) * per;
      for (int k = 0; k < 17; k++) { /* the densify() order with 4 points a side */
        int side = k / 4, t = k % 4;
        double f = t / 4.0;
        if (k == 16) side = 0, f = 0;
        double *px = &x[base + k], *py = &y[base + k];
        switch (side) {
          case 0: *px = e[0] + f * (e[2] - e[0]), *py = e[1]; break;
          case 1: *px = e[2], *py = e[1] + f * (e[3] - e[1]); break;
          case 2: *px = e[2] - f * (e[2] - e[0]), *py = e[3]; break;
          default: *px = e[0], *py = e[3] - f * (e[3] - e[1]); break;
        }
      }
    }
  st = ih_crs_transform_to(crs, "EPSG:4326", x, y, ntiles * per, err);
  if (st == IH_OK) {
    json_w w;
    json_w_init(&w);
    json_w_object(&w);
    json_w_kv_str(&w, "type", "FeatureCollection");
    json_w_key(&w, "features");
    json_w_array(&w);
    for (int j = 0; j < s.tiles_y; j++)
      for (int i = 0; i < s.tiles_x; i++) {
        size_t base = ((size_t)j * s.tiles_x + i) * per;
        json_w_object(&w);
        json_w_kv_str(&w, "type", "Feature");
        json_w_key(&w, "properties");
        json_w_object(&w);
        json_w_kv_int(&w, "i", i);
        json_w_kv_int(&w, "j", j);
        json_w_object_end(&w);
        json_w_key(&w, "geometry");
        json_w_object(&w);
        json_w_kv_str(&w, "type", "Polygon");
        json_w_key(&w, "coordinates");
        json_w_array(&w);
        ring_json(&w, x + base, y + base, per);
        json_w_array_end(&w);
        json_w_object_end(&w);
        json_w_object_end(&w);
      }
    json_w_array_end(&w);
    json_w_object_end(&w);
    *out = json_w_take(&w, NULL);
    if (!*out) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  free(x), free(y);
  ih_crs_free(crs);
  catalog_snapshot_free(&s);
  return st;
}
