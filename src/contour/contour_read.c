/* src/contour/contour_read.c: contour lines from any vector file OGR reads (GeoJSON, DXF,
 * Shapefile, GeoPackage, ...) as an ih_contour_set on a DEM, for scoring contours that
 * other tools made (isohyp/contour.h, ih_contours_read).
 *
 * Per line (LineString; the parts of MultiLineStrings and collections; polygon rings;
 * curves linearised by OGR):
 *   - level: a numeric (or numeric-text) field named level, elev, elevation or z, in any
 *     case (gdal_contour writes ELEV, isohyp "level"); else the mean Z of a 3D line whose
 *     Z are not all 0 (DXF as Karttapullautin and GDAL write it: z = the level); else the
 *     median of the DEM (bilinear between pixel centres) at the line's vertices inside it,
 *     rounded to the nearest base + k*interval;
 *   - clipped to the rectangle of the DEM's pixel centres (the domain of the score), by
 *     segment (Liang–Barsky); a ring that is cut becomes open pieces;
 *   - direction: as the file declares it, when the feature has a text field "higher"
 *     (contour.h, IH_CONTOUR_HIGHER_FIELD; any case) holding "right" (higher ground on
 *     the line's right: kept as it is; isohyp's own GeoJSON, GeoPackage and Shapefile
 *     write it) or "left" (reversed); the DEM is not asked then. Otherwise (KP's DXF,
 *     gdal_contour, hand-made sets, .omap files: Mapper keeps no such convention through
 *     its editing) at every vertex the DEM 0.2 pixel to the right and to the left of the
 *     line (along the normal of the bisector of its segments) is compared with the level;
 *     the line is reversed when the votes say the higher side is the left one (contour.h:
 *     higher ground on the right). Rings as well as open lines; on a ring less than 0.8
 *     pixel wide or high the offset is a quarter of the smaller of the two, so that the
 *     inner sample stays inside it (0.2 pixel would cross a ring of 0.2 pixel, which the
 *     normal form keeps on 1 m pixels, and leave it backwards).
 * Features whose text field "code" holds an ISOM code (three digits, optionally ".N")
 * other than 101, 102 and 103 are skipped, as the .omap reader skips those symbols: an
 * isohyp GeoJSON also holds vegetation areas (401-410), buildings (521), cliffs, boulders
 * and north lines.
 * The file's CRS is not transformed: the lines must be in the DEM's map coordinates.
 * Written here because OGR gives geometries, not contours: levels, clipping and
 * direction are the scorer's conventions. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gdal.h>
#include <ogr_api.h>
#include <libxml/parser.h>
#include <libxml/xmlerror.h>
#include <libxml/globals.h>
#include <libxml/tree.h>

#include "contour/contour_internal.h"
#include "map/omap_read.h"
#include "isohyp/contour.h"
#include "isohyp/georef.h"

typedef struct {
  double *xy;
  size_t n, cap;
} vbuf;

typedef struct {
  double level;
  int closed;
  size_t off, n; /* into the pool, in points */
} rline;

typedef struct {
  const ih_raster *dem;
  double interval, base;
  double xmin, xmax, ymin, ymax; /* pixel-centre rectangle */
  double *pool;
  size_t npool, cappool;
  rline *lines;
  size_t nlines, caplines;
  ih_contour_read_stats st;
  int nomem;
  int declared; /* the current feature's declared direction: +1 higher ground on the
                 * right, -1 on the left, 0 none (oriented by the DEM) */
} reader;

static int vpush(vbuf *b, double x, double y) {
  if (b->n == b->cap) {
    size_t c = b->cap ? 2 * b->cap : 256;
    double *p = realloc(b->xy, 2 * c * sizeof *p);
    if (!p) return -1;
    b->xy = p;
    b->cap = c;
  }
  b->xy[2 * b->n] = x;
  b->xy[2 * b->n + 1] = y;
  b->n++;
  return 0;
}

/* Bilinear DEM value at map (x, y) between pixel centres; NAN outside or missing. */
static double dem_at(const ih_raster *r, double x, double y) {
  double fi = (x - r->x0) / r->dx - 0.5, fj = (r->y0 - y) / r->dy - 0.5;
  if (!(fi >= 0 && fj >= 0 && fi <= (double)r->nx - 1 && fj <= (double)r->ny - 1)) return NAN;
  size_t i = (size_t)fi, j = (size_t)fj;
  if (i >= r->nx - 1) i = r->nx - 2;
  if (j >= r->ny - 1) j = r->ny - 2;
  double u = fi - (double)i, v = fj - (double)j;
  const float *z = r->z + j * r->nx + i;
  float a = z[0], b = z[1], c = z[r->nx], d = z[r->nx + 1];
  if (ih_raster_missing(r, a) || ih_raster_missing(r, b) || ih_raster_missing(r, c) ||
      ih_raster_missing(r, d))
    return NAN;
  return (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * c + u * d);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Add points [xy, n) as a line of the set. */
static int add_line(reader *R, const double *xy, size_t n, int closed, double level) {
  if (n < 2) return 0;
  if (R->npool + n > R->cappool) {
    size_t c = R->cappool ? R->cappool : 4096;
    while (c < R->npool + n) c *= 2;
    double *p = realloc(R->pool, 2 * c * sizeof *p);
    if (!p) return -1;
    R->pool = p;
    R->cappool = c;
  }
  if (R->nlines == R->caplines) {
    size_t c = R->caplines ? 2 * R->caplines : 64;
    rline *p = realloc(R->lines, c * sizeof *p);
    if (!p) return -1;
    R->lines = p;
    R->caplines = c;
  }
  memcpy(R->pool + 2 * R->npool, xy, 2 * n * sizeof *xy);
  R->lines[R->nlines++] = (rline){level, closed, R->npool, n};
  R->npool += n;
  return 0;
}

/* Clip the line to the pixel-centre rectangle and add the pieces. */
static int clip_add(reader *R, const double *xy, size_t n, int closed, double level) {
  int all_in = 1;
  for (size_t k = 0; k < n && all_in; k++)
    all_in = xy[2 * k] >= R->xmin && xy[2 * k] <= R->xmax && xy[2 * k + 1] >= R->ymin &&
             xy[2 * k + 1] <= R->ymax;
  if (all_in) return add_line(R, xy, n, closed, level);
  vbuf b = {0};
  int rc = 0;
  for (size_t k = 0; k + 1 < n && !rc; k++) {
    double x0 = xy[2 * k], y0 = xy[2 * k + 1], dx = xy[2 * k + 2] - x0, dy = xy[2 * k + 3] - y0;
    double t0, t1;
    int ok = ih_clip_segment(x0, y0, dx, dy, R->xmin, R->xmax, R->ymin, R->ymax, &t0, &t1);
    if (!ok || t0 > t1) {
      rc = add_line(R, b.xy, b.n, 0, level);
      b.n = 0;
      continue;
    }
    double ax = x0 + t0 * dx, ay = y0 + t0 * dy, bx = x0 + t1 * dx, by = y0 + t1 * dy;
    if (t0 > 0) { /* entering: a new piece */
      rc = add_line(R, b.xy, b.n, 0, level);
      b.n = 0;
    }
    if (!rc && (b.n == 0 || b.xy[2 * b.n - 2] != ax || b.xy[2 * b.n - 1] != ay))
      rc = vpush(&b, ax, ay);
    if (!rc) rc = vpush(&b, bx, by);
    if (!rc && t1 < 1) { /* leaving */
      rc = add_line(R, b.xy, b.n, 0, level);
      b.n = 0;
    }
  }
  if (!rc) rc = add_line(R, b.xy, b.n, 0, level);
  free(b.xy);
  return rc;
}

static void reverse_xy(double *xy, size_t n) {
  for (size_t a = 0, b = n ? n - 1 : 0; a < b; a++, b--) {
    double tx = xy[2 * a], ty = xy[2 * a + 1];
    xy[2 * a] = xy[2 * b], xy[2 * a + 1] = xy[2 * b + 1];
    xy[2 * b] = tx, xy[2 * b + 1] = ty;
  }
}

/* Reverse the line when the DEM says its higher side is on the left; 1 when reversed.
 * Each vertex votes with the DEM 0.2 pixel to its right (above the level: +1, below: -1)
 * and 0.2 pixel to its left (below the level: +1, above: -1); samples outside the DEM or
 * missing do not vote, so vertices at the border still count with their inner side.
 * A ring less than 0.8 pixel wide or high: a quarter of the smaller of the two instead. */
static int orient(const reader *R, double *xy, size_t n, int closed, double level) {
  const ih_raster *d = R->dem;
  size_t m = closed ? n - 1 : n;
  long vote = 0;
  double off = 0.2 * d->dx;
  if (closed) {
    double x0 = xy[0], x1 = xy[0], y0 = xy[1], y1 = xy[1];
    for (size_t k = 1; k < m; k++) {
      x0 = fmin(x0, xy[2 * k]), x1 = fmax(x1, xy[2 * k]);
      y0 = fmin(y0, xy[2 * k + 1]), y1 = fmax(y1, xy[2 * k + 1]);
    }
    off = fmin(off, 0.25 * fmin(x1 - x0, y1 - y0));
  }
  for (size_t k = 0; k < m; k++) {
    double tx = 0, ty = 0;
    size_t kp = closed ? (k + m - 1) % m : (k ? k - 1 : k);
    size_t kn = closed ? (k + 1) % m : (k + 1 < m ? k + 1 : k);
    double ax = xy[2 * k] - xy[2 * kp], ay = xy[2 * k + 1] - xy[2 * kp + 1];
    double bx = xy[2 * kn] - xy[2 * k], by = xy[2 * kn + 1] - xy[2 * k + 1];
    double la = hypot(ax, ay), lb = hypot(bx, by);
    if (la > 0) tx += ax / la, ty += ay / la;
    if (lb > 0) tx += bx / lb, ty += by / lb;
    double l = hypot(tx, ty);
    if (!(l > 0)) continue;
    double nx = ty / l * off, ny = -tx / l * off; /* to the right */
    double zr = dem_at(d, xy[2 * k] + nx, xy[2 * k + 1] + ny);
    double zl = dem_at(d, xy[2 * k] - nx, xy[2 * k + 1] - ny);
    if (!isnan(zr)) vote += (zr > level) - (zr < level);
    if (!isnan(zl)) vote += (zl < level) - (zl > level);
  }
  if (vote >= 0) return 0;
  reverse_xy(xy, n);
  return 1;
}

/* The declared direction of a feature (contour.h, IH_CONTOUR_HIGHER_FIELD): +1 "right",
 * -1 "left" (either case), 0 when the field is missing, empty or holds anything else. */
static int field_higher(OGRFeatureH f, OGRFeatureDefnH defn) {
  int i = OGR_FD_GetFieldIndex(defn, IH_CONTOUR_HIGHER_FIELD); /* case-insensitive */
  if (i < 0 || OGR_Fld_GetType(OGR_FD_GetFieldDefn(defn, i)) != OFTString ||
      !OGR_F_IsFieldSetAndNotNull(f, i))
    return 0;
  const char *s = OGR_F_GetFieldAsString(f, i);
  return !strcasecmp(s, IH_CONTOUR_HIGHER_RIGHT) ? 1 : !strcasecmp(s, "left") ? -1 : 0;
}

static int field_level(OGRFeatureH f, OGRFeatureDefnH defn, double *level) {
  static const char *names[] = {"level", "elev", "elevation", "z"};
  int nf = OGR_FD_GetFieldCount(defn);
  for (size_t w = 0; w < sizeof names / sizeof *names; w++)
    for (int i = 0; i < nf; i++) {
      OGRFieldDefnH fd = OGR_FD_GetFieldDefn(defn, i);
      if (strcasecmp(OGR_Fld_GetNameRef(fd), names[w])) continue;
      if (!OGR_F_IsFieldSetAndNotNull(f, i)) continue;
      OGRFieldType t = OGR_Fld_GetType(fd);
      if (t == OFTReal || t == OFTInteger || t == OFTInteger64) {
        *level = OGR_F_GetFieldAsDouble(f, i);
        if (isfinite(*level)) return 1;
      } else if (t == OFTString) {
        const char *s = OGR_F_GetFieldAsString(f, i);
        char *end;
        double v = strtod(s, &end);
        if (end != s && *end == 0 && isfinite(v)) {
          *level = v;
          return 1;
        }
      }
    }
  return 0;
}

/* One simple line geometry. */
static int do_line(reader *R, OGRGeometryH g, int have_field, double field_lv) {
  int n = OGR_G_GetPointCount(g);
  if (n < 2) {
    R->st.skipped++;
    return 0;
  }
  vbuf b = {0};
  double zsum = 0;
  int znonzero = 0, is3d = OGR_G_GetCoordinateDimension(g) == 3;
  for (int i = 0; i < n; i++) {
    double x = OGR_G_GetX(g, i), y = OGR_G_GetY(g, i), z = OGR_G_GetZ(g, i);
    if (!isfinite(x) || !isfinite(y)) continue;
    if (b.n && b.xy[2 * b.n - 2] == x && b.xy[2 * b.n - 1] == y) continue; /* repeated */
    if (vpush(&b, x, y)) {
      free(b.xy);
      return -1;
    }
    zsum += z;
    znonzero |= z != 0;
  }
  int closed = b.n >= 4 && b.xy[0] == b.xy[2 * b.n - 2] && b.xy[1] == b.xy[2 * b.n - 1];
  double level = NAN;
  if (have_field) {
    level = field_lv;
    R->st.level_field++;
  } else if (is3d && znonzero) {
    level = zsum / (double)b.n;
    R->st.level_z++;
  } else {
    double *v = malloc((b.n ? b.n : 1) * sizeof *v);
    size_t m = 0;
    if (!v) {
      free(b.xy);
      return -1;
    }
    for (size_t k = 0; k < b.n; k++) {
      double z = dem_at(R->dem, b.xy[2 * k], b.xy[2 * k + 1]);
      if (!isnan(z)) v[m++] = z;
    }
    if (m) {
      qsort(v, m, sizeof *v, cmp_double);
      double med = m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
      level = R->base + nearbyint((med - R->base) / R->interval) * R->interval;
      R->st.level_dem++;
    }
    free(v);
  }
  if (isnan(level) || b.n < 2) {
    R->st.skipped++;
    free(b.xy);
    return 0;
  }
  R->st.features++;
  if (R->declared) { /* the file says which side is higher: honoured, not checked */
    R->st.declared++;
    if (R->declared < 0) {
      reverse_xy(b.xy, b.n);
      R->st.reversed++;
    }
  } else if (orient(R, b.xy, b.n, closed, level))
    R->st.reversed++;
  int rc = clip_add(R, b.xy, b.n, closed, level);
  free(b.xy);
  return rc;
}

/* Whether a feature names an ISOM symbol other than the contours (see the header). */
static int other_isom_code(OGRFeatureH f, OGRFeatureDefnH defn) {
  int i = OGR_FD_GetFieldIndex(defn, "code");
  if (i < 0 || OGR_Fld_GetType(OGR_FD_GetFieldDefn(defn, i)) != OFTString || !OGR_F_IsFieldSetAndNotNull(f, i))
    return 0;
  const char *s = OGR_F_GetFieldAsString(f, i);
  int digits = strlen(s) >= 3 && s[0] >= '0' && s[0] <= '9' && s[1] >= '0' && s[1] <= '9' &&
               s[2] >= '0' && s[2] <= '9' && (s[3] == '\0' || s[3] == '.');
  return digits && strncmp(s, "101", 3) && strncmp(s, "102", 3) && strncmp(s, "103", 3);
}

static int do_geom(reader *R, OGRGeometryH g, int have_field, double lv) {
  if (!g) return 0;
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  switch (t) {
    case wkbLineString:
    case wkbLinearRing: return do_line(R, g, have_field, lv);
    case wkbMultiLineString:
    case wkbPolygon:
    case wkbMultiPolygon:
    case wkbGeometryCollection:
      for (int i = 0; i < OGR_G_GetGeometryCount(g); i++)
        if (do_geom(R, OGR_G_GetGeometryRef(g, i), have_field, lv)) return -1;
      return 0;
    case wkbCircularString:
    case wkbCompoundCurve:
    case wkbMultiCurve:
    case wkbCurvePolygon: {
      OGRGeometryH lin = OGR_G_GetLinearGeometry(g, 0, NULL);
      int rc = lin ? do_geom(R, lin, have_field, lv) : 0;
      if (lin) OGR_G_DestroyGeometry(lin);
      return rc;
    }
    default: R->st.skipped++; return 0;
  }
}


/* ---- contours from an OpenOrienteering Mapper file --------------------------------
 * Objects of the symbols coded 101, 102 and 103 (contour, index contour, form line),
 * their paper coordinates (µm, y down) taken back to the ground through the file's
 * georeferencing (reference point, grivation, combined scale factor, scale: the inverse
 * of the transform src/geo/georef.c writes), Bézier segments flattened to 8 chords.
 * Levels come from the DEM (the file has none), directions are checked against it. */

static int omap_object(reader *R, const ih_georef *g, const char *text) {
  ih_map_vertex *v = NULL;
  size_t cap = 0, n = ih__omap_coords(text, &v, &cap);
  if (n == (size_t)-1) {
    free(v);
    return -1;
  }
  OGRGeometryH line = OGR_G_CreateGeometry(wkbLineString);
  for (size_t k = 0; k < n;) {
    double gx, gy;
    if ((v[k].flags & 1) && k + 3 < n) {
      for (int s = 0; s < 8; s++) {
        double t = s / 8.0, u = 1 - t, a = u * u * u, b = 3 * u * u * t, c = 3 * u * t * t, d = t * t * t;
        ih_georef_to_ground(g, a * v[k].x + b * v[k + 1].x + c * v[k + 2].x + d * v[k + 3].x,
                            a * v[k].y + b * v[k + 1].y + c * v[k + 2].y + d * v[k + 3].y,
                            &gx, &gy);
        OGR_G_AddPoint_2D(line, gx, gy);
      }
      k += 3;
    } else {
      ih_georef_to_ground(g, v[k].x, v[k].y, &gx, &gy);
      OGR_G_AddPoint_2D(line, gx, gy);
      k++;
    }
  }
  free(v);
  int rc = do_line(R, line, 0, NAN);
  OGR_G_DestroyGeometry(line);
  return rc;
}

/* The file is untrusted XML: parsed by ih__omap_parse (src/map/omap_read.c: no network,
 * no external DTD, no entity substitution, libxml2's default limits, nothing printed). */
static ih_status read_omap(reader *R, const char *path, const char *data, size_t size,
                           ih_error *err) {
  xmlDocPtr doc;
  ih_status pst = ih__omap_parse(path, data, size, &doc, err);
  if (pst) return pst;
  xmlNodePtr root = xmlDocGetRootElement(doc);
  ih_georef g;
  if ((pst = ih__omap_georef(doc, path, &g, err))) {
    xmlFreeDoc(doc);
    return pst;
  }
  /* the ids of the contour symbols */
  int ids[64], nids = 0;
  xmlNodePtr syms = ih__xml_find(root, "symbols");
  for (xmlNodePtr sy = syms ? syms->children : NULL; sy; sy = sy->next) {
    if (sy->type != XML_ELEMENT_NODE || strcmp((const char *)sy->name, "symbol")) continue;
    char code[16];
    if (ih__xml_attr_text(sy, "code", code, sizeof code) &&
        (!strcmp(code, "101") || !strcmp(code, "102") || !strcmp(code, "103")) && nids < 64)
      ids[nids++] = (int)ih__xml_attr_l(sy, "id", 0, INT_MAX, -1);
  }
  int rc = 0;
  for (xmlNodePtr part = ih__xml_find(root, "parts"); part && !rc; part = NULL)
    for (xmlNodePtr pa = part->children; pa && !rc; pa = pa->next) {
      xmlNodePtr objs = pa->type == XML_ELEMENT_NODE ? ih__xml_find(pa->children, "objects") : NULL;
      for (xmlNodePtr ob = objs ? objs->children : NULL; ob && !rc; ob = ob->next) {
        if (ob->type != XML_ELEMENT_NODE || strcmp((const char *)ob->name, "object")) continue;
        int sid = (int)ih__xml_attr_l(ob, "symbol", 0, INT_MAX, -1), keep = 0;
        for (int k = 0; k < nids; k++) keep |= ids[k] == sid;
        xmlNodePtr coords = keep ? ih__xml_find(ob->children, "coords") : NULL;
        if (!coords) continue;
        char *text = ih__xml_text(coords);
        rc = text ? omap_object(R, &g, text) : -1;
        free(text);
      }
    }
  xmlFreeDoc(doc);
  if (rc) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory reading the contours", path);
  if (!nids) return ih_fail(err, IH_ERR_FORMAT, "%s: no contour symbols (101, 102, 103) in the map", path);
  return IH_OK;
}

static int cmp_rline(const void *a, const void *b) {
  const rline *x = a, *y = b;
  if (x->level != y->level) return x->level < y->level ? -1 : 1;
  return (x->off > y->off) - (x->off < y->off);
}

/* data: the bytes of an .omap/.xmap file named path (ih__omap_contours_parse), or NULL:
 * read the file at path, by its extension. */
static ih_status read_contours(const char *path, const char *data, size_t size,
                               const ih_raster *dem, double interval, double base,
                               ih_contour_set *out, ih_contour_read_stats *stats,
                               ih_error *err) {
  memset(out, 0, sizeof *out);
  if (stats) memset(stats, 0, sizeof *stats);
  if (!dem || !dem->z || dem->nx < 2 || dem->ny < 2)
    return ih_fail(err, IH_ERR_ARG, "%s: the DEM must be at least 2 x 2 pixels", path);
  if (!(interval > 0) || !isfinite(base))
    return ih_fail(err, IH_ERR_ARG, "%s: bad interval or base", path);
  const char *ext = strrchr(path, '.');
  int is_omap = data || (ext && (!strcasecmp(ext, ".omap") || !strcasecmp(ext, ".xmap")));
  if (!is_omap) GDALAllRegister();
  GDALDatasetH ds = is_omap ? NULL : GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds && !is_omap) return ih_fail(err, IH_ERR_IO, "%s: cannot open as a vector file (%s)", path, CPLGetLastErrorMsg());
  reader R;
  memset(&R, 0, sizeof R);
  R.dem = dem;
  R.interval = interval;
  R.base = base;
  R.xmin = dem->x0 + 0.5 * dem->dx;
  R.xmax = dem->x0 + ((double)dem->nx - 0.5) * dem->dx;
  R.ymax = dem->y0 - 0.5 * dem->dy;
  R.ymin = dem->y0 - ((double)dem->ny - 0.5) * dem->dy;
  int rc = 0;
  if (is_omap) {
    ih_status st = read_omap(&R, path, data, size, err);
    if (st) {
      free(R.pool), free(R.lines);
      return st;
    }
  }
  for (int l = 0; ds && l < GDALDatasetGetLayerCount(ds) && !rc; l++) {
    OGRLayerH layer = GDALDatasetGetLayer(ds, l);
    OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while (!rc && (f = OGR_L_GetNextFeature(layer))) {
      double lv = NAN;
      int hf = field_level(f, defn, &lv);
      R.declared = field_higher(f, defn);
      OGRGeometryH g = OGR_F_GetGeometryRef(f);
      if (!g || other_isom_code(f, defn)) R.st.skipped++;
      else rc = do_geom(&R, g, hf, lv);
      OGR_F_Destroy(f);
    }
  }
  if (ds) GDALClose(ds);
  if (rc) {
    free(R.pool), free(R.lines);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory reading the contours", path);
  }
  if (R.nlines) qsort(R.lines, R.nlines, sizeof *R.lines, cmp_rline); /* NULL when none */
  out->lines = calloc(R.nlines ? R.nlines : 1, sizeof *out->lines);
  if (!out->lines) {
    free(R.pool), free(R.lines);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  }
  out->count = R.nlines;
  out->pool_ = R.pool;
  out->interval = interval;
  out->base = base;
  for (size_t i = 0; i < R.nlines; i++) {
    ih_polyline *L = &out->lines[i];
    L->level = R.lines[i].level;
    L->closed = R.lines[i].closed;
    L->n = R.lines[i].n;
    L->xy = R.pool + 2 * R.lines[i].off;
  }
  free(R.lines);
  if (stats) *stats = R.st;
  return IH_OK;
}

ih_status ih_contours_read(const char *path, const ih_raster *dem, double interval, double base,
                           ih_contour_set *out, ih_contour_read_stats *stats, ih_error *err) {
  return read_contours(path, NULL, 0, dem, interval, base, out, stats, err);
}

ih_status ih__omap_contours_parse(const char *data, size_t size, const char *name,
                                  const ih_raster *dem, double interval, double base,
                                  ih_contour_set *out, ih_contour_read_stats *stats,
                                  ih_error *err) {
  return read_contours(name, data ? data : "", size, dem, interval, base, out, stats, err);
}
