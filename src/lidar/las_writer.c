/* src/lidar/las_writer.c: write a plain LAS file, streaming (see isohyp/las_writer.h).
 *
 * Layout per ASPRS LAS 1.2 §2.2–2.6 (227-byte header, point formats 0–3) and LAS 1.4
 * R15 §2.4–2.6 (375-byte header, point format 6, legacy counts zero as R15 requires).
 * The CRS record follows the GeoTIFF 1.0 GeoKeyDirectoryTag layout (§2.4: header
 * {1, 1, 0, n} then {key, location 0, count 1, value} sorted by key) for 1.2, OGC WKT1
 * as PROJ prints it for 1.4. Written here rather than taken from LASlib/PDAL: the
 * format is small, and isohyp needs only plain LAS from its own points with an
 * all-or-nothing output file, without a C++ dependency.
 */
#define _DEFAULT_SOURCE
#include "isohyp/las_writer.h"
#include "base/output_set.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <proj.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "ih_version.h"

#define IH_LASW_BUF (1u << 20) /* bytes buffered before a write() */

struct ih_las_writer {
  char *path;     /* target */
  char *tmp;      /* temporary file beside it */
  ih__temp *tmp_reg; /* tmp registered for a signal handler (base/output_set.h) */
  int fd;
  int failed;
  ih_las_writer_options o;
  int version_minor;
  uint16_t header_size, record_length;
  uint32_t offset_to_points;
  uint64_t count;
  uint64_t by_return[15];
  int32_t imin[3], imax[3];
  uint8_t *buf;
  size_t buf_used;
};

/* ---- little-endian stores ---- */
static void put16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
static void put32(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}
static void put64(uint8_t *p, uint64_t v) {
  for (int i = 0; i < 8; i++) p[i] = (uint8_t)(v >> (8 * i));
}
static void putd(uint8_t *p, double d) {
  uint64_t u;
  memcpy(&u, &d, sizeof u);
  put64(p, u);
}
static void put_text(uint8_t *p, const char *s, size_t n) {
  size_t len = strlen(s);
  memcpy(p, s, len < n ? len : n); /* the rest stays NUL */
}

void ih_las_writer_options_default(ih_las_writer_options *o) {
  memset(o, 0, sizeof *o);
  o->point_format = 1;
  o->scale[0] = o->scale[1] = o->scale[2] = 0.01;
  o->adjusted_gps_time = 1;
}

static ih_status write_all(ih_las_writer *w, const uint8_t *p, size_t n, ih_error *err) {
  while (n > 0) {
    ssize_t k = write(w->fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      w->failed = 1;
      return ih_fail(err, IH_ERR_IO, "%s: writing failed: %s", w->path,
                     k < 0 ? strerror(errno) : "no progress");
    }
    p += k;
    n -= (size_t)k;
  }
  return IH_OK;
}

static ih_status flush_buf(ih_las_writer *w, ih_error *err) {
  ih_status st = write_all(w, w->buf, w->buf_used, err);
  w->buf_used = 0;
  return st;
}

/* ---- CRS records, with PROJ ---- */

typedef struct crs_info {
  int linear_unit;   /* EPSG unit code of the projected CRS's first axis */
  int vertical_unit;
  char *wkt;         /* malloc'd WKT1 (format 6 only) */
} crs_info;

static int unit_code(PJ_CONTEXT *ctx, PJ *crs) {
  PJ *cs = proj_crs_get_coordinate_system(ctx, crs);
  if (!cs) return 0;
  const char *auth = NULL, *code = NULL;
  int ok = proj_cs_get_axis_info(ctx, cs, 0, NULL, NULL, NULL, NULL, NULL, &auth, &code);
  int v = (ok && auth && code && !strcmp(auth, "EPSG")) ? atoi(code) : 0;
  proj_destroy(cs);
  return v;
}

static PJ *crs_from_epsg(PJ_CONTEXT *ctx, int epsg) {
  char code[16];
  snprintf(code, sizeof code, "%d", epsg);
  return proj_create_from_database(ctx, "EPSG", code, PJ_CATEGORY_CRS, 0, NULL);
}

static ih_status describe_crs(const char *path, const ih_las_writer_options *o, crs_info *ci,
                              ih_error *err) {
  memset(ci, 0, sizeof *ci);
  if (!o->epsg && !o->vertical_epsg) return IH_OK;
  PJ_CONTEXT *ctx = proj_context_create();
  if (!ctx) return ih_fail(err, IH_ERR_NOMEM, "%s: cannot create a PROJ context", path);
  proj_log_level(ctx, PJ_LOG_NONE);
  ih_status st = IH_OK;
  PJ *h = NULL, *v = NULL, *both = NULL;
  if (o->epsg) {
    h = crs_from_epsg(ctx, o->epsg);
    if (!h || proj_get_type(h) != PJ_TYPE_PROJECTED_CRS) {
      st = ih_fail(err, IH_ERR_CRS, "%s: EPSG:%d is not a projected CRS that PROJ knows", path,
                   o->epsg);
      goto done;
    }
    ci->linear_unit = unit_code(ctx, h);
    if (!ci->linear_unit) {
      st = ih_fail(err, IH_ERR_CRS, "%s: EPSG:%d has no EPSG linear unit", path, o->epsg);
      goto done;
    }
  }
  if (o->vertical_epsg) {
    v = crs_from_epsg(ctx, o->vertical_epsg);
    if (!v || proj_get_type(v) != PJ_TYPE_VERTICAL_CRS) {
      st = ih_fail(err, IH_ERR_CRS, "%s: EPSG:%d is not a vertical CRS that PROJ knows", path,
                   o->vertical_epsg);
      goto done;
    }
    ci->vertical_unit = unit_code(ctx, v);
    if (!ci->vertical_unit) {
      st = ih_fail(err, IH_ERR_CRS, "%s: EPSG:%d has no EPSG unit", path, o->vertical_epsg);
      goto done;
    }
  }
  if (o->point_format == 6) {
    PJ *use = h ? h : v;
    if (h && v) {
      char def[64];
      snprintf(def, sizeof def, "EPSG:%d+%d", o->epsg, o->vertical_epsg);
      both = proj_create(ctx, def);
      if (!both || proj_get_type(both) != PJ_TYPE_COMPOUND_CRS) {
        st = ih_fail(err, IH_ERR_CRS, "%s: cannot combine EPSG:%d and EPSG:%d", path, o->epsg,
                     o->vertical_epsg);
        goto done;
      }
      use = both;
    }
    const char *wkt = proj_as_wkt(ctx, use, PJ_WKT1_GDAL, NULL);
    if (!wkt || !(ci->wkt = strdup(wkt))) {
      st = ih_fail(err, IH_ERR_CRS, "%s: PROJ gives no WKT for the CRS", path);
      goto done;
    }
  }
done:
  proj_destroy(both);
  proj_destroy(h);
  proj_destroy(v);
  proj_context_destroy(ctx);
  return st;
}

/* One VLR header (54 bytes) into p. */
static void vlr_header(uint8_t *p, const char *user, uint16_t id, uint16_t len, const char *desc) {
  memset(p, 0, 54);
  put_text(p + 2, user, 16);
  put16(p + 18, id);
  put16(p + 20, len);
  put_text(p + 22, desc, 32);
}

/* The header (with zero counts and bounds: patched at close) and the VLRs. */
static ih_status write_start(ih_las_writer *w, const crs_info *ci, ih_error *err) {
  const ih_las_writer_options *o = &w->o;
  uint16_t keys[4 + 4 * 6];
  int nk = 0;
  size_t wkt_len = ci->wkt ? strlen(ci->wkt) + 1 : 0;
  if (o->point_format != 6 && (o->epsg || o->vertical_epsg)) {
    uint16_t entries[6][2];
    int n = 0;
    if (o->epsg) {
      entries[n][0] = 1024, entries[n++][1] = 1;                         /* GTModelType: projected */
      entries[n][0] = 1025, entries[n++][1] = 1;                         /* GTRasterType: area */
      entries[n][0] = 3072, entries[n++][1] = (uint16_t)o->epsg;        /* ProjectedCSType */
      entries[n][0] = 3076, entries[n++][1] = (uint16_t)ci->linear_unit; /* ProjLinearUnits */
    }
    if (o->vertical_epsg) {
      entries[n][0] = 4096, entries[n++][1] = (uint16_t)o->vertical_epsg; /* VerticalCSType */
      entries[n][0] = 4099, entries[n++][1] = (uint16_t)ci->vertical_unit; /* VerticalUnits */
    }
    keys[0] = 1, keys[1] = 1, keys[2] = 0, keys[3] = (uint16_t)n;
    for (int i = 0; i < n; i++) {
      keys[4 + 4 * i] = entries[i][0];
      keys[5 + 4 * i] = 0;
      keys[6 + 4 * i] = 1;
      keys[7 + 4 * i] = entries[i][1];
    }
    nk = 4 + 4 * n;
  }
  if (wkt_len > 65535)
    return ih_fail(err, IH_ERR_CRS, "%s: the CRS's WKT is %zu bytes, a VLR holds 65535", w->path,
                   wkt_len);
  size_t vlr_bytes = (nk ? 54 + 2 * (size_t)nk : 0) + (wkt_len ? 54 + wkt_len : 0);
  uint32_t nvlr = (nk ? 1 : 0) + (wkt_len ? 1 : 0);
  w->offset_to_points = (uint32_t)(w->header_size + vlr_bytes);

  uint8_t *p = w->buf;
  memset(p, 0, w->header_size + vlr_bytes);
  memcpy(p, "LASF", 4);
  put16(p + 4, o->file_source_id);
  put16(p + 6, (uint16_t)((o->adjusted_gps_time ? 1 : 0) | (o->point_format == 6 ? 16 : 0)));
  p[24] = 1;
  p[25] = (uint8_t)w->version_minor;
  put_text(p + 26, o->system_identifier ? o->system_identifier : "OTHER", 32);
  put_text(p + 58, o->generating_software ? o->generating_software : "isohyp " IH_VERSION, 32);
  uint16_t day = o->creation_day, year = o->creation_year;
  if (year == 0) {
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    day = (uint16_t)(tm.tm_yday + 1);
    year = (uint16_t)(tm.tm_year + 1900);
  }
  put16(p + 90, day);
  put16(p + 92, year);
  put16(p + 94, w->header_size);
  put32(p + 96, w->offset_to_points);
  put32(p + 100, nvlr);
  p[104] = (uint8_t)o->point_format;
  put16(p + 105, w->record_length);
  for (int i = 0; i < 3; i++) {
    putd(p + 131 + 8 * i, o->scale[i]);
    putd(p + 155 + 8 * i, o->offset[i]);
  }
  uint8_t *q = p + w->header_size;
  if (nk) {
    vlr_header(q, "LASF_Projection", 34735, (uint16_t)(2 * nk), "GeoKeyDirectoryTag");
    for (int i = 0; i < nk; i++) put16(q + 54 + 2 * i, keys[i]);
    q += 54 + 2 * nk;
  }
  if (wkt_len) {
    vlr_header(q, "LASF_Projection", 2112, (uint16_t)wkt_len, "OGC WKT");
    memcpy(q + 54, ci->wkt, wkt_len);
  }
  w->buf_used = w->header_size + vlr_bytes;
  return flush_buf(w, err);
}

ih_status ih_las_writer_open(const char *path, const ih_las_writer_options *opts,
                             ih_las_writer **out, ih_error *err) {
  *out = NULL;
  ih_las_writer_options o;
  if (opts) o = *opts;
  else ih_las_writer_options_default(&o);
  if (!path || !*path) return ih_fail(err, IH_ERR_ARG, "LAS writer: no output path");
  int f = o.point_format;
  if (!(f >= 0 && f <= 3) && f != 6)
    return ih_fail(err, IH_ERR_ARG, "%s: point format %d cannot be written (0–3 or 6)", path, f);
  for (int i = 0; i < 3; i++)
    if (!(o.scale[i] > 0) || !isfinite(o.scale[i]) || !isfinite(o.offset[i]))
      return ih_fail(err, IH_ERR_ARG, "%s: %c scale %g / offset %g is unusable", path, "xyz"[i],
                     o.scale[i], o.offset[i]);
  if (o.epsg < 0 || o.epsg > 65535 || o.vertical_epsg < 0 || o.vertical_epsg > 65535)
    return ih_fail(err, IH_ERR_ARG, "%s: EPSG code %d does not fit a GeoKey (1..65535)", path,
                   o.epsg < 0 || o.epsg > 65535 ? o.epsg : o.vertical_epsg);
  if (o.creation_year && (o.creation_day < 1 || o.creation_day > 366))
    return ih_fail(err, IH_ERR_ARG, "%s: creation day %u is not a day of the year", path,
                   o.creation_day);

  crs_info ci;
  ih_status st = describe_crs(path, &o, &ci, err);
  if (st) return st;

  ih_las_writer *w = calloc(1, sizeof *w);
  size_t plen = strlen(path);
  if (w) {
    w->fd = -1;
    w->path = strdup(path);
    w->tmp = malloc(2 * plen + 80);
    w->buf = malloc(IH_LASW_BUF);
  }
  if (!w || !w->path || !w->tmp || !w->buf) {
    free(ci.wkt);
    ih_las_writer_abort(w);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory for the LAS writer", path);
  }
  w->o = o;
  w->version_minor = f == 6 ? 4 : 2;
  w->header_size = f == 6 ? 375 : 227;
  w->record_length = (uint16_t)ih_las_format_size(f);
  for (int i = 0; i < 3; i++) w->imin[i] = INT32_MAX, w->imax[i] = INT32_MIN;

  /* The temporary name: base/output_set.h's (pid and a sequence number: unique among
   * concurrent writers), created exclusively so nothing else is overwritten. */
  for (unsigned k = 0; k < 100 && w->fd < 0; k++) {
    if (ih__temp_name(path, w->tmp, 2 * plen + 80, NULL)) {
      errno = ENAMETOOLONG;
      break;
    }
    w->fd = open(w->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (w->fd < 0 && errno != EEXIST) break;
  }
  if (w->fd >= 0) w->tmp_reg = ih__temp_register(w->tmp, 0);
  if (w->fd < 0) {
    int e = errno;
    free(ci.wkt);
    free(w->tmp);
    w->tmp = NULL; /* nothing to remove */
    ih_las_writer_abort(w);
    return ih_fail(err, IH_ERR_IO, "%s: cannot create a temporary file in its folder: %s", path,
                   strerror(e));
  }
  st = write_start(w, &ci, err);
  free(ci.wkt);
  if (st) {
    ih_las_writer_abort(w);
    return st;
  }
  *out = w;
  return IH_OK;
}

static int quantize(double v, double scale, double offset, int32_t *out) {
  double q = nearbyint((v - offset) / scale);
  if (!(q >= -2147483648.0 && q <= 2147483647.0)) return -1;
  *out = (int32_t)q;
  return 0;
}

ih_status ih_las_writer_add(ih_las_writer *w, const ih_point *pts, size_t n, ih_error *err) {
  if (w->failed) return ih_fail(err, IH_ERR_ARG, "%s: the writer failed before", w->path);
  const int f = w->o.point_format;
  const size_t rl = w->record_length;
  for (size_t i = 0; i < n; i++) {
    const ih_point *p = &pts[i];
    int32_t X[3];
    if (w->o.raw_xyz) {
      X[0] = p->X, X[1] = p->Y, X[2] = p->Z;
    } else {
      const double v[3] = {p->x, p->y, p->z};
      for (int k = 0; k < 3; k++)
        if (quantize(v[k], w->o.scale[k], w->o.offset[k], &X[k])) {
          w->failed = 1;
          return ih_fail(err, IH_ERR_ARG, "%s: point %llu: %c = %g does not fit scale %g and "
                         "offset %g", w->path, (unsigned long long)(w->count + 1), "xyz"[k],
                         v[k], w->o.scale[k], w->o.offset[k]);
        }
    }
    int max_ret = f == 6 ? 15 : 7;
    if (p->return_number > max_ret || p->number_of_returns > max_ret ||
        (f != 6 && p->classification > 31)) {
      w->failed = 1;
      return ih_fail(err, IH_ERR_ARG, "%s: point %llu: return %u of %u, class %u cannot be "
                     "stored in point format %d", w->path, (unsigned long long)(w->count + 1),
                     p->return_number, p->number_of_returns, p->classification, f);
    }
    if (f != 6 && w->count == UINT32_MAX) {
      w->failed = 1;
      return ih_fail(err, IH_ERR_ARG, "%s: more than %u points do not fit a LAS 1.2 file "
                     "(point format 6 writes LAS 1.4)", w->path, UINT32_MAX);
    }
    if (w->buf_used + rl > IH_LASW_BUF && flush_buf(w, err)) return err ? err->code : IH_ERR_IO;
    uint8_t *r = w->buf + w->buf_used;
    memset(r, 0, rl);
    put32(r, (uint32_t)X[0]);
    put32(r + 4, (uint32_t)X[1]);
    put32(r + 8, (uint32_t)X[2]);
    put16(r + 12, p->intensity);
    if (f != 6) {
      r[14] = (uint8_t)((p->return_number & 7) | ((p->number_of_returns & 7) << 3));
      r[15] = (uint8_t)((p->classification & 31) | ((p->flags & 7) << 5));
      if (f == 1 || f == 3) putd(r + 20, p->gps_time);
    } else {
      r[14] = (uint8_t)((p->return_number & 15) | ((p->number_of_returns & 15) << 4));
      r[15] = (uint8_t)(p->flags & 15);
      r[16] = p->classification;
      putd(r + 22, p->gps_time);
    }
    w->buf_used += rl;
    for (int k = 0; k < 3; k++) {
      if (X[k] < w->imin[k]) w->imin[k] = X[k];
      if (X[k] > w->imax[k]) w->imax[k] = X[k];
    }
    if (p->return_number >= 1 && p->return_number <= (f == 6 ? 15 : 5))
      w->by_return[p->return_number - 1]++;
    w->count++;
  }
  return IH_OK;
}

uint64_t ih_las_writer_count(const ih_las_writer *w) { return w->count; }

void ih_las_writer_abort(ih_las_writer *w) {
  if (!w) return;
  if (w->fd >= 0) close(w->fd);
  if (w->tmp) unlink(w->tmp);
  ih__temp_release(w->tmp_reg);
  free(w->tmp);
  free(w->path);
  free(w->buf);
  free(w);
}

ih_status ih_las_writer_close(ih_las_writer *w, ih_error *err) {
  if (w->failed) {
    ih_status st = ih_fail(err, IH_ERR_ARG, "%s: the writer failed before; nothing written",
                           w->path);
    ih_las_writer_abort(w);
    return st;
  }
  ih_status st = flush_buf(w, err);
  if (st) {
    ih_las_writer_abort(w);
    return st;
  }
  const int f = w->o.point_format;
  /* The patch: bytes 107..(header end) hold counts and bounds (scale/offset rewritten
   * as they were). */
  uint8_t h[375];
  memset(h, 0, sizeof h);
  if (f != 6) {
    put32(h + 107, (uint32_t)w->count);
    for (int i = 0; i < 5; i++) put32(h + 111 + 4 * i, (uint32_t)w->by_return[i]);
  } /* format 6: legacy counts stay 0 */
  for (int i = 0; i < 3; i++) {
    putd(h + 131 + 8 * i, w->o.scale[i]);
    putd(h + 155 + 8 * i, w->o.offset[i]);
    double mn = 0, mx = 0;
    if (w->count) {
      mn = w->imin[i] * w->o.scale[i] + w->o.offset[i] + 0.0;
      mx = w->imax[i] * w->o.scale[i] + w->o.offset[i] + 0.0;
    }
    putd(h + 179 + 16 * i, mx);
    putd(h + 187 + 16 * i, mn);
  }
  if (f == 6) {
    /* 227 waveform offset 0, 235 EVLR offset (none: 0), 243 EVLR count 0 */
    put64(h + 247, w->count);
    for (int i = 0; i < 15; i++) put64(h + 255 + 8 * i, w->by_return[i]);
  }
  size_t from = 107, to = w->header_size;
  if (pwrite(w->fd, h + from, to - from, (off_t)from) != (ssize_t)(to - from)) {
    st = ih_fail(err, IH_ERR_IO, "%s: patching the header failed: %s", w->path, strerror(errno));
    ih_las_writer_abort(w);
    return st;
  }
  if (fsync(w->fd) != 0) {
    st = ih_fail(err, IH_ERR_IO, "%s: sync failed: %s", w->path, strerror(errno));
    ih_las_writer_abort(w);
    return st;
  }
  int fd = w->fd;
  w->fd = -1;
  if (close(fd) != 0) {
    st = ih_fail(err, IH_ERR_IO, "%s: closing failed: %s", w->path, strerror(errno));
    ih_las_writer_abort(w);
    return st;
  }
  if (rename(w->tmp, w->path) != 0) {
    st = ih_fail(err, IH_ERR_IO, "%s: renaming %s onto it failed: %s", w->path, w->tmp,
                 strerror(errno));
    ih_las_writer_abort(w);
    return st;
  }
  free(w->tmp);
  w->tmp = NULL;
  ih_las_writer_abort(w); /* frees what is left, removes nothing, releases tmp_reg */
  return IH_OK;
}
