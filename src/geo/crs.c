/* src/geo/crs.c: a point cloud's coordinate reference system from its LAS VLRs, built
 * with PROJ (the library, 9.x C API): see include/isohyp/crs.h for the rules.
 *
 * Follows ASPRS LAS 1.4 R15 §2.5 (the WKT and GeoTIFF CRS VLRs, the global_encoding WKT
 * bit) and the GeoTIFF 1.0 specification §2.4 (GeoKeyDirectoryTag layout) and §6.3
 * (key codes). PROJ does all geodesy; this file only decodes the VLRs, applies the
 * precedence rules and the GeoTIFF unit keys, and turns PROJ's results into plain
 * numbers and sentences. (libgeotiff could decode the keys but needs a TIFF handle;
 * the dozen keys used here are simpler to read directly.)
 */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <proj.h>
#include <proj_experimental.h>

#include "isohyp/crs.h"
#include "lidar/las_internal.h"

#define US_FOOT (1200.0 / 3937.0)

/* A PROJ context with the last message PROJ logged (PROJ would print it otherwise). */
typedef struct ctxbox {
  PJ_CONTEXT *ctx;
  char msg[512];
} ctxbox;

static void log_to_box(void *app, int level, const char *msg) {
  (void)level;
  ctxbox *b = app;
  snprintf(b->msg, sizeof b->msg, "%s", msg ? msg : "");
}

static ctxbox *box_new(void) {
  ctxbox *b = calloc(1, sizeof *b);
  if (!b) return NULL;
  b->ctx = proj_context_create();
  if (!b->ctx) {
    free(b);
    return NULL;
  }
  proj_log_func(b->ctx, b, log_to_box);
  proj_log_level(b->ctx, PJ_LOG_ERROR);
  return b;
}

static void box_free(ctxbox *b) {
  if (!b) return;
  proj_context_destroy(b->ctx);
  free(b);
}

/* Growing '\n'-separated warning text. */
typedef struct wbuf {
  char *s;
  size_t len, cap;
  int oom;
} wbuf;

static void wadd(wbuf *w, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void wadd(wbuf *w, const char *fmt, ...) {
  char line[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  size_t n = strlen(line), need = w->len + n + 2;
  if (need > w->cap) {
    size_t cap = w->cap ? w->cap : 256;
    while (cap < need) cap *= 2;
    char *s = realloc(w->s, cap);
    if (!s) {
      w->oom = 1;
      return;
    }
    w->s = s;
    w->cap = cap;
  }
  if (w->len) w->s[w->len++] = '\n';
  memcpy(w->s + w->len, line, n + 1);
  w->len += n;
}

struct ih_crs {
  ctxbox *box;       /* owned when owns_box */
  int owns_box;
  PJ *pj;            /* the whole CRS; NULL: not rebuilt (user-defined) */
  PJ *horiz;         /* its horizontal part, BoundCRS unwrapped (identification, units) */
  PJ *horiz_t;       /* its horizontal part as given (transformations) */
  ih_crs_source source;
  ih_crs_kind kind;
  int epsg, declared_epsg, vertical_epsg;
  char name[256];
  char unit_name[64];
  double unit_to_metre;
  char vunit_name[64];
  double vunit_to_metre;
  int vunit_known;
  int has_area;
  double area[4]; /* west, south, east, north in degrees */
  char area_name[160];
  char *wkt;
  char *warnings;
};

static ih_crs *crs_new(ctxbox *box, ih_crs_source src) {
  ih_crs *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->box = box;
  c->source = src;
  snprintf(c->name, sizeof c->name, "unknown");
  return c;
}

void ih_crs_free(ih_crs *c) {
  if (!c) return;
  proj_destroy(c->horiz_t);
  proj_destroy(c->horiz);
  proj_destroy(c->pj);
  free(c->wkt);
  free(c->warnings);
  if (c->owns_box) box_free(c->box);
  free(c);
}

static const char *unit_label(const char *proj_name, double f) {
  if (fabs(f - 1.0) < 1e-9) return "metre";
  if (fabs(f - 0.3048) < 1e-10) return "foot";
  if (fabs(f - US_FOOT) < 1e-10) return "US survey foot";
  return proj_name && *proj_name ? proj_name : "unknown unit";
}

static int same_factor(double a, double b) { return fabs(a - b) <= 1e-9 * fmax(fabs(a), fabs(b)); }

static int epsg_of(const PJ *p) {
  const char *auth = p ? proj_get_id_auth_name(p, 0) : NULL;
  const char *code = p ? proj_get_id_code(p, 0) : NULL;
  if (!auth || !code || strcmp(auth, "EPSG") != 0) return 0;
  return atoi(code);
}

/* Unique best EPSG match of an equivalent definition (confidence >= 70), else 0. */
static int identify_epsg(PJ_CONTEXT *ctx, const PJ *crs) {
  int *conf = NULL;
  PJ_OBJ_LIST *l = proj_identify(ctx, crs, "EPSG", NULL, &conf);
  int code = 0;
  if (l) {
    int n = proj_list_get_count(l);
    if (n >= 1 && conf[0] >= 70 && (n == 1 || conf[1] < conf[0])) {
      PJ *o = proj_list_get(ctx, l, 0);
      code = epsg_of(o);
      proj_destroy(o);
    }
    proj_list_destroy(l);
  }
  proj_int_list_destroy(conf);
  return code;
}

static PJ *unwrap_bound(PJ_CONTEXT *ctx, PJ *p) {
  if (p && proj_get_type(p) == PJ_TYPE_BOUND_CRS) {
    PJ *base = proj_get_source_crs(ctx, p);
    if (base) {
      proj_destroy(p);
      return base;
    }
  }
  return p;
}

static void axis_unit(PJ_CONTEXT *ctx, const PJ *crs, int axis, const char **name, double *f) {
  *name = NULL;
  *f = 0;
  PJ *cs = proj_crs_get_coordinate_system(ctx, crs);
  if (!cs) return;
  if (axis < proj_cs_get_axis_count(ctx, cs))
    proj_cs_get_axis_info(ctx, cs, axis, NULL, NULL, NULL, f, name, NULL, NULL);
  proj_destroy(cs);
}

/* Fill everything derived from c->pj (which c owns). identify_renamed: identify a copy
 * named "unknown" (a CRS built by changing an EPSG CRS's units keeps the old name,
 * which would make proj_identify find the old CRS). */
static void crs_derive(ih_crs *c, int identify_renamed) {
  PJ_CONTEXT *ctx = c->box->ctx;
  PJ *base = proj_clone(ctx, c->pj);
  base = unwrap_bound(ctx, base);
  PJ *h = NULL, *v = NULL;
  PJ_TYPE t = base ? proj_get_type(base) : PJ_TYPE_UNKNOWN;
  if (t == PJ_TYPE_COMPOUND_CRS) {
    PJ *h0 = proj_crs_get_sub_crs(ctx, base, 0);
    c->horiz_t = h0 ? proj_clone(ctx, h0) : NULL;
    h = unwrap_bound(ctx, h0);
    v = unwrap_bound(ctx, proj_crs_get_sub_crs(ctx, base, 1));
  } else if (t == PJ_TYPE_VERTICAL_CRS) {
    v = proj_clone(ctx, base);
  } else {
    h = proj_clone(ctx, base);
    c->horiz_t = proj_clone(ctx, c->pj);
  }
  c->horiz = h;
  const char *nm = base ? proj_get_name(base) : NULL;
  if (nm && *nm && strcmp(nm, "unknown") != 0 && strcmp(nm, "unnamed") != 0)
    snprintf(c->name, sizeof c->name, "%s", nm);
  else if (h && v)
    snprintf(c->name, sizeof c->name, "%s + %s", proj_get_name(h), proj_get_name(v));
  else if (h)
    snprintf(c->name, sizeof c->name, "%s", proj_get_name(h));
  else if (nm && *nm)
    snprintf(c->name, sizeof c->name, "%s", nm);

  PJ_TYPE ht = h ? proj_get_type(h) : PJ_TYPE_UNKNOWN;
  c->kind = ht == PJ_TYPE_PROJECTED_CRS                                          ? IH_CRS_KIND_PROJECTED
            : ht == PJ_TYPE_GEOGRAPHIC_2D_CRS || ht == PJ_TYPE_GEOGRAPHIC_3D_CRS ? IH_CRS_KIND_GEOGRAPHIC
            : ht == PJ_TYPE_GEOCENTRIC_CRS                                       ? IH_CRS_KIND_GEOCENTRIC
                                                                                 : IH_CRS_KIND_OTHER;
  const char *un;
  double f;
  if (h) {
    axis_unit(ctx, h, 0, &un, &f);
    if (c->kind == IH_CRS_KIND_GEOGRAPHIC) {
      snprintf(c->unit_name, sizeof c->unit_name, "%s", un ? un : "degree");
      c->unit_to_metre = 0;
    } else {
      snprintf(c->unit_name, sizeof c->unit_name, "%s", unit_label(un, f));
      c->unit_to_metre = f;
    }
  }
  if (v) {
    axis_unit(ctx, v, 0, &un, &f);
    snprintf(c->vunit_name, sizeof c->vunit_name, "%s", unit_label(un, f));
    c->vunit_to_metre = f;
    c->vunit_known = f > 0;
    c->vertical_epsg = epsg_of(v);
  } else if (ht == PJ_TYPE_GEOGRAPHIC_3D_CRS) {
    axis_unit(ctx, h, 2, &un, &f);
    snprintf(c->vunit_name, sizeof c->vunit_name, "%s", unit_label(un, f));
    c->vunit_to_metre = f;
    c->vunit_known = f > 0;
  } else if (c->kind == IH_CRS_KIND_GEOCENTRIC) {
    snprintf(c->vunit_name, sizeof c->vunit_name, "%s", c->unit_name);
    c->vunit_to_metre = c->unit_to_metre;
    c->vunit_known = 1;
  }
  if (!c->vunit_known) {
    if (c->kind == IH_CRS_KIND_PROJECTED) {
      snprintf(c->vunit_name, sizeof c->vunit_name, "%s", c->unit_name);
      c->vunit_to_metre = c->unit_to_metre;
    } else {
      snprintf(c->vunit_name, sizeof c->vunit_name, "metre");
      c->vunit_to_metre = 1;
    }
  }
  if (h) {
    c->epsg = epsg_of(h);
    if (!c->epsg) {
      if (identify_renamed) {
        PJ *u = proj_alter_name(ctx, h, "unknown");
        if (u) {
          c->epsg = identify_epsg(ctx, u);
          proj_destroy(u);
        }
      } else {
        c->epsg = identify_epsg(ctx, h);
      }
    }
    const char *an = NULL;
    double w, s, e, n;
    if (proj_get_area_of_use(ctx, h, &w, &s, &e, &n, &an) && w > -1000) {
      c->has_area = 1;
    } else if (c->epsg) {
      char def[32];
      snprintf(def, sizeof def, "EPSG:%d", c->epsg);
      PJ *ref = proj_create(ctx, def);
      if (ref && proj_get_area_of_use(ctx, ref, &w, &s, &e, &n, &an) && w > -1000) c->has_area = 1;
      if (c->has_area) snprintf(c->area_name, sizeof c->area_name, "%s", an ? an : "");
      proj_destroy(ref);
    }
    if (c->has_area) {
      c->area[0] = w, c->area[1] = s, c->area[2] = e, c->area[3] = n;
      if (!c->area_name[0]) snprintf(c->area_name, sizeof c->area_name, "%s", an ? an : "");
      size_t l = strlen(c->area_name);
      while (l && (c->area_name[l - 1] == '.' || c->area_name[l - 1] == ' ')) c->area_name[--l] = 0;
    }
  }
  proj_destroy(v);
  proj_destroy(base);
  const char *wkt = proj_as_wkt(ctx, c->pj, PJ_WKT2_2019, NULL);
  if (wkt) c->wkt = strdup(wkt);
}

/* ---- GeoTIFF keys ---- */

typedef struct gkey {
  uint16_t id, loc, count, value;
} gkey;

typedef struct geokeys {
  gkey keys[256];
  int n;
  const uint8_t *dbl;
  size_t n_dbl;
  const uint8_t *ascii;
  size_t n_ascii;
} geokeys;

static const gkey *gk_find(const geokeys *g, int id) {
  for (int i = 0; i < g->n; i++)
    if (g->keys[i].id == id) return &g->keys[i];
  return NULL;
}

/* A SHORT key's value, or -1 when absent or not a SHORT. */
static int gk_short(const geokeys *g, int id) {
  const gkey *k = gk_find(g, id);
  if (!k || k->loc != 0) return -1;
  return k->value;
}

static int gk_double(const geokeys *g, int id, double *out) {
  const gkey *k = gk_find(g, id);
  if (!k || k->loc != 34736 || k->count < 1 || (size_t)k->value + 1 > g->n_dbl) return 0;
  *out = ih_led(g->dbl + 8 * (size_t)k->value);
  return 1;
}

static int gk_ascii(const geokeys *g, int id, char *buf, size_t size) {
  const gkey *k = gk_find(g, id);
  if (!k || k->loc != 34737 || !g->ascii || (size_t)k->value >= g->n_ascii || size == 0) return 0;
  size_t n = k->count;
  if (n > g->n_ascii - k->value) n = g->n_ascii - k->value;
  if (n > size - 1) n = size - 1;
  size_t o = 0;
  for (size_t i = 0; i < n; i++) {
    char ch = (char)g->ascii[k->value + i];
    if (ch == '|' || ch == '\0') break;
    buf[o++] = isprint((unsigned char)ch) ? ch : '?';
  }
  buf[o] = '\0';
  return o > 0;
}

/* Parse the directory; 0 and a reason in why when unusable. */
static int geokeys_parse(const ih_las_header *h, geokeys *g, char *why, size_t why_size) {
  memset(g, 0, sizeof *g);
  const ih_vlr *d = ih_las_find_vlr(h, "LASF_Projection", 34735);
  if (!d) return 0;
  if (d->length < 8) {
    snprintf(why, why_size, "the GeoKeyDirectory VLR has %llu bytes, fewer than its 8-byte header",
             (unsigned long long)d->length);
    return 0;
  }
  const uint8_t *p = d->data;
  unsigned version = ih_le16(p), nkeys = ih_le16(p + 6);
  if (version != 1) {
    snprintf(why, why_size, "the GeoKeyDirectory has version %u, not 1", version);
    return 0;
  }
  if (8 + 8 * (uint64_t)nkeys > d->length) {
    snprintf(why, why_size, "the GeoKeyDirectory lists %u keys but holds only %llu", nkeys,
             (unsigned long long)((d->length - 8) / 8));
    return 0;
  }
  if (nkeys > 256) nkeys = 256;
  for (unsigned i = 0; i < nkeys; i++) {
    const uint8_t *e = p + 8 + 8 * i;
    gkey k = {ih_le16(e), ih_le16(e + 2), ih_le16(e + 4), ih_le16(e + 6)};
    g->keys[g->n++] = k;
  }
  const ih_vlr *dv = ih_las_find_vlr(h, "LASF_Projection", 34736);
  if (dv && dv->data) {
    g->dbl = dv->data;
    g->n_dbl = (size_t)(dv->length / 8);
  }
  const ih_vlr *av = ih_las_find_vlr(h, "LASF_Projection", 34737);
  if (av && av->data) {
    g->ascii = av->data;
    g->n_ascii = (size_t)av->length;
  }
  return 1;
}

/* Linear unit of a GeoTIFF unit code (EPSG unit codes; 32767 with a size key). */
static int geotiff_unit(PJ_CONTEXT *ctx, const geokeys *g, int code, int size_key, double *f,
                        char *name, size_t name_size) {
  if (code == 32767) {
    if (gk_double(g, size_key, f) && *f > 0) {
      snprintf(name, name_size, "%s", unit_label("user-defined unit", *f));
      return 1;
    }
    return 0;
  }
  char cs[16];
  snprintf(cs, sizeof cs, "%d", code);
  const char *nm = NULL, *cat = NULL;
  if (!proj_uom_get_info_from_database(ctx, "EPSG", cs, &nm, f, &cat) || !cat ||
      strcmp(cat, "linear") != 0 || !(*f > 0))
    return 0;
  snprintf(name, name_size, "%s", unit_label(nm, *f));
  return 1;
}

/* Change a projected or vertical CRS's axis unit; returns the new object or NULL. */
static PJ *alter_unit(PJ_CONTEXT *ctx, const PJ *crs, const char *uname, double f, int code) {
  char cs[16];
  snprintf(cs, sizeof cs, "%d", code);
  return proj_crs_alter_cs_linear_unit(ctx, crs, uname, f, code == 32767 ? NULL : "EPSG",
                                       code == 32767 ? NULL : cs);
}

typedef struct candidate {
  ih_crs *crs;          /* usable CRS, or NULL */
  int present;          /* the VLR exists */
  int user_defined;     /* the keys describe a user-defined CRS (crs may still be NULL) */
  char ud_name[256];
  int ud_kind;
  double ud_unit;       /* from ProjLinearUnits, 0 unknown */
  char ud_unit_name[64];
  double ud_vunit;
  char ud_vunit_name[64];
} candidate;

static const char *kind_word(ih_crs_kind k) {
  switch (k) {
    case IH_CRS_KIND_PROJECTED: return "projected";
    case IH_CRS_KIND_GEOGRAPHIC: return "geographic";
    case IH_CRS_KIND_GEOCENTRIC: return "geocentric";
    case IH_CRS_KIND_OTHER: return "other";
    default: return "unknown";
  }
}

static void build_geotiff(const ih_las_header *h, const char *name, ctxbox *box, wbuf *w,
                          candidate *out) {
  PJ_CONTEXT *ctx = box->ctx;
  geokeys *g = malloc(sizeof *g);
  if (!g) {
    w->oom = 1;
    return;
  }
  char why[256] = "";
  if (!geokeys_parse(h, g, why, sizeof why)) {
    if (ih_las_find_vlr(h, "LASF_Projection", 34735)) {
      out->present = 1;
      wadd(w, "%s: the GeoTIFF keys are unusable: %s.", name, why);
    }
    free(g);
    return;
  }
  out->present = 1;
  int model = gk_short(g, 1024), pcs = gk_short(g, 3072), gcs = gk_short(g, 2048);
  int lin = gk_short(g, 3076), vcs = gk_short(g, 4096), vun = gk_short(g, 4099);
  char cit[200] = "";
  if (!gk_ascii(g, 3073, cit, sizeof cit)) gk_ascii(g, 1026, cit, sizeof cit);
  const char *citp = cit;
  if (!strncmp(citp, "PCS Name = ", 11)) citp += 11;

  double lf = 0, vf = 0;
  char lname[64] = "", vname[64] = "";
  if (lin > 0 && !geotiff_unit(ctx, g, lin, 3077, &lf, lname, sizeof lname)) {
    wadd(w, "%s: ProjLinearUnitsGeoKey %d is not a linear unit PROJ knows; ignored.", name, lin);
    lf = 0;
  }
  if (vun > 0 && !geotiff_unit(ctx, g, vun, 0, &vf, vname, sizeof vname)) {
    wadd(w, "%s: VerticalUnitsGeoKey %d is not a linear unit PROJ knows; ignored.", name, vun);
    vf = 0;
  }
  PJ *hz = NULL;
  int declared = 0, renamed = 0;
  char def[32];
  if (pcs > 0 && pcs < 32767) {
    declared = pcs;
    snprintf(def, sizeof def, "EPSG:%d", pcs);
    hz = proj_create(ctx, def);
    if (!hz || proj_get_type(hz) != PJ_TYPE_PROJECTED_CRS) {
      wadd(w, "%s: ProjectedCSTypeGeoKey %d is not a projected CRS in PROJ's EPSG database.", name,
           pcs);
      proj_destroy(hz);
      hz = NULL;
    } else if (lf > 0) {
      const char *un;
      double f;
      axis_unit(ctx, hz, 0, &un, &f);
      if (f > 0 && !same_factor(f, lf)) {
        PJ *a = alter_unit(ctx, hz, lname, lf, lin);
        if (a) {
          char old[200];
          snprintf(old, sizeof old, "%s", proj_get_name(hz));
          PJ *u = proj_alter_name(ctx, a, "unknown");
          int code = u ? identify_epsg(ctx, u) : 0;
          proj_destroy(u);
          PJ *ref = NULL;
          if (code) {
            snprintf(def, sizeof def, "EPSG:%d", code);
            ref = proj_create(ctx, def);
          }
          if (ref) {
            wadd(w, "%s: the GeoTIFF keys name EPSG:%d \"%s\", whose coordinates are in %s, but "
                    "ProjLinearUnitsGeoKey says %s (%d); isohyp follows the units key and reads the "
                    "coordinates as %s, which makes the CRS EPSG:%d \"%s\".",
                 name, pcs, old, unit_label(un, f), lname, lin, lname, code, proj_get_name(ref));
            proj_destroy(a);
            a = ref;
          } else {
            char nn[sizeof old + sizeof lname + sizeof " (axes in )"];
            snprintf(nn, sizeof nn, "%s (axes in %s)", old, lname);
            PJ *b = proj_alter_name(ctx, a, nn);
            if (b) {
              proj_destroy(a);
              a = b;
            }
            renamed = 1;
            wadd(w, "%s: the GeoTIFF keys name EPSG:%d \"%s\", whose coordinates are in %s, but "
                    "ProjLinearUnitsGeoKey says %s (%d); isohyp follows the units key and reads the "
                    "coordinates as %s (no EPSG code matches that combination).",
                 name, pcs, old, unit_label(un, f), lname, lin, lname);
          }
          proj_destroy(hz);
          hz = a;
        }
      }
    }
  } else if (pcs == 32767 || (model == 1 && pcs <= 0)) {
    out->user_defined = 1;
    out->ud_kind = IH_CRS_KIND_PROJECTED;
  } else if (gcs > 0 && gcs < 32767) {
    declared = gcs;
    snprintf(def, sizeof def, "EPSG:%d", gcs);
    hz = proj_create(ctx, def);
    PJ_TYPE t = hz ? proj_get_type(hz) : PJ_TYPE_UNKNOWN;
    if (t != PJ_TYPE_GEOGRAPHIC_2D_CRS && t != PJ_TYPE_GEOGRAPHIC_3D_CRS) {
      wadd(w, "%s: GeographicTypeGeoKey %d is not a geographic CRS in PROJ's EPSG database.", name,
           gcs);
      proj_destroy(hz);
      hz = NULL;
    }
  } else if (gcs == 32767 || model == 2) {
    out->user_defined = 1;
    out->ud_kind = IH_CRS_KIND_GEOGRAPHIC;
  } else if (model == 3) {
    out->user_defined = 1;
    out->ud_kind = IH_CRS_KIND_GEOCENTRIC;
  } else if (pcs < 0 && gcs < 0) {
    wadd(w, "%s: the GeoTIFF keys name no projected or geographic CRS.", name);
  }

  /* A user-defined CRS: try its citation as an exact EPSG name. */
  if (out->user_defined && *citp) {
    PJ_TYPE types[3] = {PJ_TYPE_PROJECTED_CRS, PJ_TYPE_GEOGRAPHIC_2D_CRS, PJ_TYPE_GEOGRAPHIC_3D_CRS};
    PJ_OBJ_LIST *l = proj_create_from_name(ctx, "EPSG", citp, types, 3, 0, 2, NULL);
    if (l && proj_list_get_count(l) == 1) {
      hz = proj_list_get(ctx, l, 0);
      if (hz && lf > 0 && proj_get_type(hz) == PJ_TYPE_PROJECTED_CRS) {
        const char *un;
        double f;
        axis_unit(ctx, hz, 0, &un, &f);
        if (!same_factor(f, lf)) {
          proj_destroy(hz);
          hz = NULL;
        }
      }
      if (hz)
        wadd(w, "%s: the GeoTIFF keys describe a user-defined CRS; its citation \"%s\" is the name "
                "of EPSG:%d, used as its CRS.", name, citp, epsg_of(hz));
    }
    proj_list_destroy(l);
  }
  if (out->user_defined && !hz) {
    snprintf(out->ud_name, sizeof out->ud_name, "user-defined%s%s%s", *citp ? " (\"" : "", citp,
             *citp ? "\")" : "");
    out->ud_unit = lf;
    snprintf(out->ud_unit_name, sizeof out->ud_unit_name, "%s", lname);
  }
  out->ud_vunit = vf;
  snprintf(out->ud_vunit_name, sizeof out->ud_vunit_name, "%s", vname);

  /* Vertical CRS. */
  PJ *vt = NULL;
  if (hz && vcs > 0 && vcs < 32767) {
    snprintf(def, sizeof def, "EPSG:%d", vcs);
    vt = proj_create(ctx, def);
    if (!vt || proj_get_type(vt) != PJ_TYPE_VERTICAL_CRS) {
      wadd(w, "%s: VerticalCSTypeGeoKey %d is not a vertical CRS in PROJ's EPSG database; ignored.",
           name, vcs);
      proj_destroy(vt);
      vt = NULL;
    } else if (vf > 0) {
      const char *un;
      double f;
      axis_unit(ctx, vt, 0, &un, &f);
      if (f > 0 && !same_factor(f, vf)) {
        PJ *a = alter_unit(ctx, vt, vname, vf, vun);
        if (a) {
          wadd(w, "%s: VerticalCSTypeGeoKey EPSG:%d \"%s\" is in %s but VerticalUnitsGeoKey says %s "
                  "(%d); heights are read as %s, as the units key says.",
               name, vcs, proj_get_name(vt), unit_label(un, f), vname, vun, vname);
          proj_destroy(vt);
          vt = a;
        }
      }
    }
  }
  if (hz) {
    PJ *whole = hz;
    if (vt) {
      char nn[256];
      snprintf(nn, sizeof nn, "%s + %s", proj_get_name(hz), proj_get_name(vt));
      whole = proj_create_compound_crs(ctx, nn, hz, vt);
      if (!whole) {
        whole = hz;
        hz = NULL;
      }
    } else {
      hz = NULL;
    }
    ih_crs *c = crs_new(box, IH_CRS_SOURCE_GEOTIFF);
    if (!c) {
      w->oom = 1;
      proj_destroy(whole);
    } else {
      c->pj = whole;
      crs_derive(c, renamed);
      c->declared_epsg = declared;
      if (!vt && vf > 0) {
        snprintf(c->vunit_name, sizeof c->vunit_name, "%s", vname);
        c->vunit_to_metre = vf;
        c->vunit_known = 1;
      }
      out->crs = c;
    }
  }
  proj_destroy(hz);
  proj_destroy(vt);
  free(g);
}

/* ---- WKT ---- */

static void build_wkt(const ih_vlr *v, const char *name, const char *what, ctxbox *box, wbuf *w,
                      candidate *out) {
  if (!v) return;
  out->present = 1;
  size_t n = (size_t)v->length;
  if (n > (1u << 20)) {
    wadd(w, "%s: the %s is %zu bytes long, too long for a WKT; ignored.", name, what, n);
    return;
  }
  char *s = malloc(n + 1);
  if (!s) {
    w->oom = 1;
    return;
  }
  if (n) memcpy(s, v->data, n);
  s[n] = '\0';
  n = strlen(s);
  while (n && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  if (!n) {
    wadd(w, "%s: the %s is empty.", name, what);
    free(s);
    return;
  }
  PJ_CONTEXT *ctx = box->ctx;
  const char *opts[] = {"STRICT=NO", NULL};
  PROJ_STRING_LIST warns = NULL, errs = NULL;
  box->msg[0] = '\0';
  PJ *p = proj_create_from_wkt(ctx, s, opts, &warns, &errs);
  free(s);
  if (p && !proj_is_crs(p)) {
    proj_destroy(p);
    p = NULL;
  }
  if (!p) {
    wadd(w, "%s: the %s is not a CRS PROJ can read%s%s.", name, what, errs && errs[0] ? ": " : "",
         errs && errs[0] ? errs[0] : "");
  } else if (errs && errs[0]) {
    char e[300];
    snprintf(e, sizeof e, "%s", errs[0]);
    char *o = e;
    for (const char *q = e; *q; q++) /* PROJ's message spans lines, with a caret line */
      if (!isspace((unsigned char)*q) && *q != '^') *o++ = *q;
      else if (o > e && o[-1] != ' ') *o++ = ' ';
    while (o > e && o[-1] == ' ') o--;
    *o = '\0';
    wadd(w, "%s: the %s has syntax errors (PROJ: %s); what PROJ recovered from it is used, and "
            "parts of it (such as a vertical CRS) may be lost.", name, what, e);
  }
  proj_string_list_destroy(warns);
  proj_string_list_destroy(errs);
  if (!p) return;
  ih_crs *c = crs_new(box, IH_CRS_SOURCE_WKT);
  if (!c) {
    proj_destroy(p);
    w->oom = 1;
    return;
  }
  c->pj = p;
  crs_derive(c, 0);
  PJ *root = unwrap_bound(ctx, proj_clone(ctx, p));
  c->declared_epsg = epsg_of(root);
  proj_destroy(root);
  if (!c->declared_epsg && c->horiz) c->declared_epsg = epsg_of(c->horiz);
  out->crs = c;
}

/* ---- comparison ---- */

static int equivalent_in(PJ_CONTEXT *ctx, const ih_crs *a, const ih_crs *b) {
  if (!same_factor(a->unit_to_metre, b->unit_to_metre)) return 0;
  if (!same_factor(a->vunit_to_metre, b->vunit_to_metre)) return 0;
  if (a->vertical_epsg && b->vertical_epsg && a->vertical_epsg != b->vertical_epsg) return 0;
  if (a->epsg && b->epsg) return a->epsg == b->epsg;
  if (!a->horiz || !b->horiz) return !a->horiz && !b->horiz && !strcmp(a->name, b->name);
  return proj_is_equivalent_to_with_ctx(ctx, a->horiz, b->horiz,
                                        PJ_COMP_EQUIVALENT_EXCEPT_AXIS_ORDER_GEOGCRS) != 0;
}

int ih_crs_equivalent(const ih_crs *a, const ih_crs *b) {
  if (!a || !b) return a == b;
  ctxbox *box = box_new();
  if (!box) return 0;
  int r = equivalent_in(box->ctx, a, b);
  box_free(box);
  return r;
}

static void describe_short(const ih_crs *c, char *buf, size_t size) {
  if (c->epsg)
    snprintf(buf, size, "EPSG:%d \"%s\" in %s", c->epsg, c->name, c->unit_name);
  else
    snprintf(buf, size, "\"%s\" (no EPSG code) in %s", c->name, c->unit_name);
}

void ih_crs_describe(const ih_crs *c, char *buf, size_t size) {
  if (!c) {
    snprintf(buf, size, "none");
    return;
  }
  char vpart[128];
  snprintf(vpart, sizeof vpart, "; vertical %s%s", c->vunit_name,
           c->vunit_known ? "" : " (assumed)");
  if (c->vertical_epsg)
    snprintf(vpart + strlen(vpart), sizeof vpart - strlen(vpart), " EPSG:%d", c->vertical_epsg);
  if (c->epsg)
    snprintf(buf, size, "EPSG:%d %s (%s, %s%s)", c->epsg, c->name, kind_word(c->kind), c->unit_name,
             vpart);
  else
    snprintf(buf, size, "%s (%s, %s%s, no EPSG code)", c->name, kind_word(c->kind),
             c->unit_name[0] ? c->unit_name : "unknown unit", vpart);
}

/* ---- public construction ---- */

static void copy_out(const char *s, char *buf, size_t size) {
  if (!buf || !size) return;
  snprintf(buf, size, "%s", s ? s : "");
}

ih_status ih_crs_from_las(const ih_las_header *h, const char *name, ih_crs **out, char *warnings,
                          size_t warnings_size, ih_error *err) {
  *out = NULL;
  copy_out("", warnings, warnings_size);
  if (!name) name = "(LAS file)";
  ctxbox *box = box_new();
  if (!box) return ih_fail(err, IH_ERR_CRS, "%s: cannot create a PROJ context", name);
  wbuf w = {0};
  candidate g = {0}, k = {0}, l = {0};
  int wkt_bit = h->version_minor >= 4 && (h->global_encoding & 0x10);
  const ih_vlr *wv = ih_las_find_vlr(h, "LASF_Projection", 2112);
  const ih_vlr *lv = ih_las_find_vlr(h, "liblas", 2112);
  build_geotiff(h, name, box, &w, &g);
  build_wkt(wv, name, "WKT VLR (LASF_Projection 2112)", box, &w, &k);
  if (!wv || !k.crs) build_wkt(lv, name, "liblas WKT VLR (liblas 2112)", box, &w, &l);

  candidate *order[3];
  const char *why;
  if (wkt_bit) {
    order[0] = &k, order[1] = &g, order[2] = &l;
    why = "LAS 1.4 files with the WKT bit of global_encoding set take their CRS from the WKT";
    if (!k.present)
      wadd(&w, "%s: the WKT bit of global_encoding is set but there is no WKT VLR.", name);
  } else {
    order[0] = &g, order[1] = &k, order[2] = &l;
    why = h->version_minor >= 4
              ? "LAS 1.4 files without the WKT bit of global_encoding take their CRS from the GeoTIFF keys"
              : "LAS 1.0-1.3 files take their CRS from the GeoTIFF keys";
  }
  candidate *prim = NULL;
  for (int i = 0; i < 3; i++)
    if (order[i]->crs) {
      prim = order[i];
      break;
    }
  if (prim && prim != order[0] && order[0]->present) {
    const char *lost = order[0] == &g ? "GeoTIFF keys" : "WKT VLR";
    wadd(&w, "%s: the %s (which take precedence) %s; the CRS comes from the %s instead.", name, lost,
         order[0]->user_defined ? "describe a user-defined CRS isohyp does not rebuild"
                                : "cannot be used",
         prim == &g ? "GeoTIFF keys" : prim == &k ? "WKT VLR" : "liblas WKT VLR");
  }
  ih_crs *res = NULL;
  if (prim) {
    res = prim->crs;
    prim->crs = NULL;
    candidate *others[3] = {&g, &k, &l};
    for (int i = 0; i < 3; i++) {
      candidate *o = others[i];
      if (o == prim) continue;
      const char *oname = o == &g ? "GeoTIFF keys" : o == &k ? "WKT VLR" : "liblas WKT VLR";
      const char *pname = prim == &g ? "GeoTIFF keys" : prim == &k ? "WKT VLR" : "liblas WKT VLR";
      char pd[400], od[400];
      describe_short(res, pd, sizeof pd);
      if (o->crs && !equivalent_in(box->ctx, res, o->crs)) {
        describe_short(o->crs, od, sizeof od);
        wadd(&w, "%s: the %s and the %s disagree: according to the %s the CRS is %s, according to the "
                 "%s it is %s; isohyp uses the %s because %s.", name, pname, oname, pname, pd, oname,
             od, pname,
             prim == &l ? "it is the only usable one" : why);
      } else if (!o->crs && o->user_defined && o->ud_unit > 0 &&
                 !same_factor(o->ud_unit, res->unit_to_metre)) {
        wadd(&w, "%s: according to the %s the unit is %s, according to the %s (%s) it is %s; isohyp "
                 "uses the %s.",
             name, oname, o->ud_unit_name, pname, res->name, res->unit_name, pname);
      }
    }
  } else if (g.user_defined) {
    res = crs_new(box, IH_CRS_SOURCE_GEOTIFF);
    if (res) {
      snprintf(res->name, sizeof res->name, "%s", g.ud_name);
      res->kind = g.ud_kind;
      if (g.ud_unit > 0) {
        snprintf(res->unit_name, sizeof res->unit_name, "%s", g.ud_unit_name);
        res->unit_to_metre = g.ud_unit;
      } else if (g.ud_kind == IH_CRS_KIND_GEOGRAPHIC) {
        snprintf(res->unit_name, sizeof res->unit_name, "degree");
      } else {
        snprintf(res->unit_name, sizeof res->unit_name, "unknown");
      }
      if (g.ud_vunit > 0) {
        snprintf(res->vunit_name, sizeof res->vunit_name, "%s", g.ud_vunit_name);
        res->vunit_to_metre = g.ud_vunit;
        res->vunit_known = 1;
      } else {
        snprintf(res->vunit_name, sizeof res->vunit_name, "%s",
                 res->unit_to_metre > 0 ? res->unit_name : "metre");
        res->vunit_to_metre = res->unit_to_metre > 0 ? res->unit_to_metre : 1;
      }
      wadd(&w, "%s: the GeoTIFF keys describe a %s CRS isohyp does not rebuild (%s) and there is no "
               "usable WKT VLR: the units are known but not the projection, so nothing can be "
               "reprojected; name the CRS with --crs.", name, kind_word(res->kind), res->name);
    } else {
      w.oom = 1;
    }
  } else if (!g.present && !k.present && !l.present) {
    wadd(&w, "%s: no coordinate reference system: the file has neither GeoTIFF keys nor a WKT VLR; "
             "name it with --crs (e.g. --crs EPSG:25832).", name);
  } else {
    wadd(&w, "%s: no usable coordinate reference system in the file's CRS VLRs; name it with --crs.",
         name);
  }
  ih_crs_free(g.crs);
  ih_crs_free(k.crs);
  ih_crs_free(l.crs);
  if (w.oom) {
    ih_crs_free(res); /* does not own the box yet */
    box_free(box);
    free(w.s);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory reading the CRS", name);
  }
  copy_out(w.s, warnings, warnings_size);
  if (res) {
    res->owns_box = 1;
    res->warnings = w.s ? w.s : strdup("");
    *out = res;
  } else {
    free(w.s);
    box_free(box);
  }
  return IH_OK;
}

ih_status ih_crs_from_user_string(const char *definition, ih_crs **out, ih_error *err) {
  *out = NULL;
  if (!definition || !*definition) return ih_fail(err, IH_ERR_ARG, "empty CRS definition");
  char def[64];
  const char *d = definition;
  size_t i = 0;
  while (definition[i] >= '0' && definition[i] <= '9') i++;
  if (i > 0 && i < 12 && definition[i] == '\0') {
    snprintf(def, sizeof def, "EPSG:%s", definition);
    d = def;
  }
  ctxbox *box = box_new();
  if (!box) return ih_fail(err, IH_ERR_CRS, "cannot create a PROJ context");
  PJ *p = proj_create(box->ctx, d);
  if (!p || !proj_is_crs(p)) {
    ih_status st = ih_fail(err, IH_ERR_CRS, "'%s' is not a coordinate reference system PROJ knows%s%s",
                           definition, box->msg[0] ? ": " : "", box->msg);
    proj_destroy(p);
    box_free(box);
    return st;
  }
  ih_crs *c = crs_new(box, IH_CRS_SOURCE_USER);
  if (!c) {
    proj_destroy(p);
    box_free(box);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  c->owns_box = 1;
  c->pj = p;
  crs_derive(c, 0);
  c->declared_epsg = c->epsg;
  c->warnings = strdup("");
  if (!c->warnings) {
    ih_crs_free(c);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  *out = c;
  return IH_OK;
}

/* ---- accessors ---- */

int ih_crs_epsg(const ih_crs *c) { return c ? c->epsg : 0; }
int ih_crs_declared_epsg(const ih_crs *c) { return c ? c->declared_epsg : 0; }
int ih_crs_vertical_epsg(const ih_crs *c) { return c ? c->vertical_epsg : 0; }
const char *ih_crs_name(const ih_crs *c) { return c ? c->name : "none"; }
ih_crs_kind ih_crs_get_kind(const ih_crs *c) { return c ? c->kind : IH_CRS_KIND_UNKNOWN; }
int ih_crs_is_geographic(const ih_crs *c) { return c && c->kind == IH_CRS_KIND_GEOGRAPHIC; }
ih_crs_source ih_crs_get_source(const ih_crs *c) { return c ? c->source : IH_CRS_SOURCE_NONE; }
const char *ih_crs_unit_name(const ih_crs *c) { return c ? c->unit_name : ""; }
double ih_crs_unit_to_metre(const ih_crs *c) { return c ? c->unit_to_metre : 0; }
const char *ih_crs_vertical_unit_name(const ih_crs *c) { return c ? c->vunit_name : ""; }
double ih_crs_vertical_unit_to_metre(const ih_crs *c) { return c ? c->vunit_to_metre : 0; }
int ih_crs_vertical_unit_known(const ih_crs *c) { return c ? c->vunit_known : 0; }
const char *ih_crs_wkt(const ih_crs *c) { return c ? c->wkt : NULL; }
const char *ih_crs_warnings(const ih_crs *c) { return c && c->warnings ? c->warnings : ""; }

const char *ih_crs_source_name(ih_crs_source s) {
  switch (s) {
    case IH_CRS_SOURCE_WKT: return "wkt";
    case IH_CRS_SOURCE_GEOTIFF: return "geotiff";
    case IH_CRS_SOURCE_USER: return "user";
    default: return "none";
  }
}

/* ---- transformations ---- */

struct ih_crs_transformer {
  ctxbox *box;
  PJ *op;
};

void ih_crs_transformer_free(ih_crs_transformer *t) {
  if (!t) return;
  proj_destroy(t->op);
  box_free(t->box);
  free(t);
}

ih_status ih_crs_transformer_new(const ih_crs *src, const ih_crs *dst, ih_crs_transformer **out,
                                 ih_error *err) {
  *out = NULL;
  if (!src || !dst) return ih_fail(err, IH_ERR_CRS, "no CRS to transform from or to");
  const ih_crs *which = !src->horiz_t ? src : !dst->horiz_t ? dst : NULL;
  if (which)
    return ih_fail(err, IH_ERR_CRS, "the CRS \"%s\" has no definition PROJ can use (user-defined); "
                   "name it with --crs", which->name);
  if (src->kind == IH_CRS_KIND_GEOCENTRIC || dst->kind == IH_CRS_KIND_GEOCENTRIC)
    return ih_fail(err, IH_ERR_CRS, "the CRS \"%s\" is geocentric: a horizontal (x, y) "
                   "transformation to or from it is not defined",
                   src->kind == IH_CRS_KIND_GEOCENTRIC ? src->name : dst->name);
  ih_crs_transformer *t = calloc(1, sizeof *t);
  if (!t) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  t->box = box_new();
  if (!t->box) {
    free(t);
    return ih_fail(err, IH_ERR_CRS, "cannot create a PROJ context");
  }
  PJ_CONTEXT *ctx = t->box->ctx;
  PJ *s = proj_clone(ctx, src->horiz_t), *d = proj_clone(ctx, dst->horiz_t);
  PJ *op = s && d ? proj_create_crs_to_crs_from_pj(ctx, s, d, NULL, NULL) : NULL;
  proj_destroy(s);
  proj_destroy(d);
  if (op) {
    t->op = proj_normalize_for_visualization(ctx, op);
    proj_destroy(op);
  }
  if (!t->op) {
    ih_status st = ih_fail(err, IH_ERR_CRS, "PROJ finds no transformation from \"%s\" to \"%s\"%s%s",
                           src->name, dst->name, t->box->msg[0] ? ": " : "", t->box->msg);
    ih_crs_transformer_free(t);
    return st;
  }
  *out = t;
  return IH_OK;
}

ih_status ih_crs_transformer_apply(ih_crs_transformer *t, double *x, double *y, size_t n,
                                   ih_error *err) {
  if (n == 0) return IH_OK;
  proj_trans_generic(t->op, PJ_FWD, x, sizeof *x, n, y, sizeof *y, n, NULL, 0, 0, NULL, 0, 0);
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < n; i++)
    if (!isfinite(x[i]) || !isfinite(y[i]) || x[i] == HUGE_VAL || y[i] == HUGE_VAL) {
      if (!bad) first = i;
      x[i] = y[i] = HUGE_VAL;
      bad++;
    }
  proj_errno_reset(t->op);
  if (bad)
    return ih_fail(err, IH_ERR_CRS, "%zu of %zu points could not be transformed (the first is point %zu)",
                   bad, n, first);
  return IH_OK;
}

ih_status ih_crs_transform_to(const ih_crs *src, const char *dst_definition, double *x, double *y,
                              size_t n, ih_error *err) {
  ih_crs *dst;
  ih_status st = ih_crs_from_user_string(dst_definition, &dst, err);
  if (st) return st;
  ih_crs_transformer *t;
  st = ih_crs_transformer_new(src, dst, &t, err);
  if (st == IH_OK) {
    st = ih_crs_transformer_apply(t, x, y, n, err);
    ih_crs_transformer_free(t);
  }
  ih_crs_free(dst);
  return st;
}

/* ---- plausibility ---- */

static void append(char *buf, size_t size, const char *line) {
  if (!buf || !size) return;
  size_t l = strlen(buf);
  if (l + 1 >= size) return;
  snprintf(buf + l, size - l, "%s%s", l ? "\n" : "", line);
}

int ih_crs_check_bounds(const ih_crs *c, const double min[3], const double max[3], const char *name,
                        char *warnings, size_t warnings_size) {
  if (!c) return 0;
  if (!name) name = "(LAS file)";
  char line[1024];
  double cx = 0.5 * (min[0] + max[0]), cy = 0.5 * (min[1] + max[1]), cz = 0.5 * (min[2] + max[2]);
  if (!isfinite(cx) || !isfinite(cy) || !isfinite(cz)) return 0;
  if (c->kind == IH_CRS_KIND_GEOGRAPHIC) {
    if (min[0] < -180 || max[0] > 360 || min[1] < -90 || max[1] > 90) {
      snprintf(line, sizeof line, "%s: the CRS \"%s\" is geographic but the points span x %.3f..%.3f, "
               "y %.3f..%.3f, which are not longitudes and latitudes: the CRS is probably wrong.",
               name, c->name, min[0], max[0], min[1], max[1]);
      append(warnings, warnings_size, line);
      return 1;
    }
    return 0;
  }
  if (c->kind == IH_CRS_KIND_GEOCENTRIC) {
    double f = c->unit_to_metre > 0 ? c->unit_to_metre : 1;
    double r = sqrt(cx * cx + cy * cy + cz * cz) * f;
    if (r < 6.30e6 || r > 6.45e6) {
      snprintf(line, sizeof line, "%s: the CRS \"%s\" is geocentric (Earth-centred X, Y, Z) but the "
               "points lie %.0f km from the Earth's centre, not near its surface (6357-6378 km): the "
               "coordinates are not geocentric and the CRS is probably wrong.",
               name, c->name, r / 1000);
      append(warnings, warnings_size, line);
      return 1;
    }
    return 0;
  }
  if (c->kind != IH_CRS_KIND_PROJECTED || !c->horiz_t) return 0;
  ih_crs *geo;
  if (ih_crs_from_user_string("EPSG:4326", &geo, NULL)) return 0;
  ih_crs_transformer *t;
  int added = 0;
  if (ih_crs_transformer_new(c, geo, &t, NULL) == IH_OK) {
    double lon = cx, lat = cy;
    if (ih_crs_transformer_apply(t, &lon, &lat, 1, NULL) != IH_OK) {
      snprintf(line, sizeof line, "%s: the points' centre (%.3f, %.3f) cannot be placed on the Earth "
               "with the CRS \"%s\": the CRS or its units are probably wrong.", name, cx, cy, c->name);
      append(warnings, warnings_size, line);
      added = 1;
    } else if (c->has_area) {
      const double m = 0.5; /* degrees of slack around the area of use */
      double w = c->area[0], s = c->area[1], e = c->area[2], n = c->area[3];
      int in_lat = lat >= s - m && lat <= n + m;
      int in_lon = w <= e ? (lon >= w - m && lon <= e + m)
                          : (lon >= w - m || lon <= e + m); /* crosses the antimeridian */
      if (!in_lat || !in_lon) {
        snprintf(line, sizeof line, "%s: with the CRS \"%s\" the points' centre lies at %.4f%c %.4f%c, "
                 "outside the area where that CRS is used (%s: %.2f..%.2f E, %.2f..%.2f N): the CRS "
                 "or its units (%s) are probably wrong.", name, c->name, fabs(lat), lat >= 0 ? 'N' : 'S',
                 fabs(lon), lon >= 0 ? 'E' : 'W', c->area_name[0] ? c->area_name : "area of use",
                 w, e, s, n, c->unit_name);
        append(warnings, warnings_size, line);
        added = 1;
      }
    }
    ih_crs_transformer_free(t);
  }
  ih_crs_free(geo);
  return added;
}
