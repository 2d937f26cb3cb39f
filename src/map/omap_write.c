/* src/map/omap_write.c: the OpenOrienteering Mapper map writer (see include/isohyp/omap.h).
 *
 * Writes Mapper's XML file format, version 9 (Mapper 0.9), in the element order and with
 * the number formats of Mapper 0.9.5's own writer (src/fileformats/xml_file_format.cpp,
 * src/core/georeferencing.cpp, src/core/objects/object.cpp, read for the format; no code
 * taken), so that Mapper re-saves the file with nothing changed but formatting:
 *   <map xmlns=".../xml/v2" version="9"> <notes> <georeferencing> <colors>
 *   <barrier version="6" required="0.6.0"> <symbols> <parts> <templates> <view> </barrier>
 * Templates (ih_omap_template): georeferenced GeoTIFFs, written as Mapper's GdalTemplate
 * (write_templates below).
 * Georeferencing attributes: scale; grid_scale_factor (the combined factor) and
 * auxiliary_scale_factor with 6 decimals; declination and grivation with 2; the projected
 * reference point with 6 and the geographic one with 8 decimals, trailing zeros dropped
 * (Mapper's numberToString). Objects: type 0 (point) or 1 (path), symbol = the symbol's
 * id, rotation (radians, %.6g as Qt's QString::number) for rotatable point symbols,
 * <coords count="n">x y[ flags];...</coords> in paper micrometres with MapCoord flags:
 * 1 curve start, 16 on the last vertex of every part, 18 (close + part end) on the
 * closing vertex of a ring.
 *
 * libxml2's xmlTextWriter does the XML (escaping, the declaration); the symbol set's
 * <color>/<symbol> elements are written as the raw text they are kept as.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libxml/xmlwriter.h>

#include "base/output_set.h"
#include "map/map_internal.h"

#define MAPPER_NS "http://openorienteering.org/apps/mapper/xml/v2"
#define COORD_MAX 2147483647.0

typedef struct writer {
  xmlTextWriterPtr w;
  int ok;
} writer;

#define X(s) ((const xmlChar *)(s))

static void raw(writer *wr, const char *s) {
  if (wr->ok && xmlTextWriterWriteRaw(wr->w, X(s)) < 0) wr->ok = 0;
}
static void start(writer *wr, const char *name) {
  if (wr->ok && xmlTextWriterStartElement(wr->w, X(name)) < 0) wr->ok = 0;
}
static void end(writer *wr) {
  if (wr->ok && xmlTextWriterEndElement(wr->w) < 0) wr->ok = 0;
}
static void attr(writer *wr, const char *name, const char *value) {
  if (wr->ok && xmlTextWriterWriteAttribute(wr->w, X(name), X(value)) < 0) wr->ok = 0;
}
static void attr_fixed(writer *wr, const char *name, double v, int precision) {
  char buf[64];
  ih__format_fixed(v, precision, buf);
  attr(wr, name, buf);
}
static void attr_long(writer *wr, const char *name, long v) {
  char buf[32];
  snprintf(buf, sizeof buf, "%ld", v);
  attr(wr, name, buf);
}
static void text_element(writer *wr, const char *name, const char *text) {
  if (wr->ok && xmlTextWriterWriteElement(wr->w, X(name), X(text)) < 0) wr->ok = 0;
}

static void write_georef(writer *wr, const ih_georef *g) {
  start(wr, "georeferencing");
  attr_long(wr, "scale", (long)g->scale);
  if (g->combined_scale_factor != 1.0 || g->auxiliary_scale_factor != 1.0) {
    if (g->combined_scale_factor != 1.0) attr_fixed(wr, "grid_scale_factor", g->combined_scale_factor, 6);
    attr_fixed(wr, "auxiliary_scale_factor", g->auxiliary_scale_factor, 6);
  }
  if (g->declination != 0.0) attr_fixed(wr, "declination", g->declination, 2);
  if (g->grivation != 0.0) attr_fixed(wr, "grivation", g->grivation, 2);
  char epsg[32];
  snprintf(epsg, sizeof epsg, "%d", g->epsg);
  char spec[48];
  snprintf(spec, sizeof spec, "+init=epsg:%d", g->epsg);
  start(wr, "projected_crs");
  attr(wr, "id", "EPSG");
  start(wr, "spec");
  attr(wr, "language", "PROJ.4");
  if (wr->ok && xmlTextWriterWriteString(wr->w, X(spec)) < 0) wr->ok = 0;
  end(wr);
  text_element(wr, "parameter", epsg);
  if (fabs(g->ref_x) + fabs(g->ref_y) != 0.0) {
    start(wr, "ref_point");
    attr_fixed(wr, "x", g->ref_x, 6);
    attr_fixed(wr, "y", g->ref_y, 6);
    end(wr);
  }
  end(wr); /* projected_crs */
  start(wr, "geographic_crs");
  attr(wr, "id", "Geographic coordinates");
  start(wr, "spec");
  attr(wr, "language", "PROJ.4");
  if (wr->ok && xmlTextWriterWriteString(wr->w, X("+proj=latlong +datum=WGS84")) < 0) wr->ok = 0;
  end(wr);
  start(wr, "ref_point_deg");
  attr_fixed(wr, "lat", g->ref_lat, 8);
  attr_fixed(wr, "lon", g->ref_lon, 8);
  end(wr);
  end(wr); /* geographic_crs */
  end(wr); /* georeferencing */
}

/* Paper coordinates of one vertex, checked against Mapper's 32-bit range. */
static int paper(const ih_georef *g, const ih_map_vertex *v, long *px, long *py) {
  double x, y;
  ih_georef_to_paper(g, v->x, v->y, &x, &y);
  x = ih_georef_round_um(x);
  y = ih_georef_round_um(y);
  if (!(fabs(x) <= COORD_MAX && fabs(y) <= COORD_MAX)) return 0;
  *px = (long)x;
  *py = (long)y;
  return 1;
}

/* Check an object against its symbol. */
static ih_status check_object(const ih_map_object *o, size_t i, const ih_symbol_info *s,
                              const char *set, ih_error *err) {
  int fits;
  switch (o->geometry) {
    case IH_MAP_POINT: fits = s->type == IH_SYMBOL_POINT; break;
    case IH_MAP_LINE: fits = s->type == IH_SYMBOL_LINE || s->type == IH_SYMBOL_COMBINED; break;
    case IH_MAP_RING:
      fits = s->type == IH_SYMBOL_LINE || s->type == IH_SYMBOL_AREA || s->type == IH_SYMBOL_COMBINED;
      break;
    default: fits = 0;
  }
  if (fits) return IH_OK;
  static const char *const GEOM[] = {"point", "open line", "ring"};
  const char *type = s->type == IH_SYMBOL_POINT  ? "point"
                     : s->type == IH_SYMBOL_LINE ? "line"
                     : s->type == IH_SYMBOL_AREA ? "area"
                     : s->type == IH_SYMBOL_TEXT ? "text"
                                                 : "combined";
  return ih_fail(err, IH_ERR_ARG, "object %zu: a %s cannot take %s symbol %s (%s) of %s", i,
                 (unsigned)o->geometry <= IH_MAP_RING ? GEOM[o->geometry] : "?", type, o->code,
                 s->name, set);
}

static ih_status write_object(writer *wr, const ih_map_object *o, size_t i, const ih_symbol_info *s,
                              const ih_georef *g, ih_sbuf *buf, ih_error *err) {
  start(wr, "object");
  attr(wr, "type", o->geometry == IH_MAP_POINT ? "0" : "1");
  attr_long(wr, "symbol", s->id);
  if (o->geometry == IH_MAP_POINT && s->rotatable) {
    double r = ih_georef_paper_rotation(g, o->angle);
    if (r != 0.0) {
      char rb[32];
      snprintf(rb, sizeof rb, "%.6g", r);
      attr(wr, "rotation", rb);
    }
  }
  buf->len = 0;
  if (buf->s) buf->s[0] = '\0';
  ih__sbuf_addf(buf, "<coords count=\"%zu\">", o->nvertices);
  for (size_t k = 0; k < o->nvertices; k++) {
    const ih_map_vertex *v = &o->vertices[k];
    long x, y;
    if (!paper(g, v, &x, &y))
      return ih_fail(err, IH_ERR_ARG,
                     "object %zu (%s): vertex %zu (%.3f, %.3f) lies beyond Mapper's coordinate "
                     "range (+-2147 m of paper from the reference point)",
                     i, o->code, k, v->x, v->y);
    unsigned f = 0;
    if (o->geometry != IH_MAP_POINT) {
      f = v->flags & (IH_MAP_CURVE_START | IH_MAP_PART_END | IH_MAP_DASH_POINT);
      if ((f & IH_MAP_PART_END) && o->geometry == IH_MAP_RING) f |= 2u; /* ClosePoint */
    }
    if (f)
      ih__sbuf_addf(buf, "%ld %ld %u;", x, y, f);
    else
      ih__sbuf_addf(buf, "%ld %ld;", x, y);
  }
  ih__sbuf_add(buf, "</coords>");
  if (o->geometry != IH_MAP_POINT) ih__sbuf_add(buf, "<pattern rotation=\"0\"><coord x=\"0\" y=\"0\"/></pattern>");
  if (buf->failed) return ih_fail(err, IH_ERR_NOMEM, "object %zu: out of memory", i);
  raw(wr, buf->s);
  end(wr);
  raw(wr, "\n");
  return IH_OK;
}

/* The templates and the view, as Mapper 0.9.5 writes them (xml_file_format.cpp
 * exportTemplates, template.cpp saveTemplateConfiguration, template_image.cpp's
 * <crs_spec>, map_view.cpp MapView::save): every template open, drawn in front of the map
 * (first_front_template 0; the map's white forest would hide anything behind it), with
 * its file name, its absolute path and its path relative to the map, as Mapper writes
 * them (Mapper 0.9.5's GdalTemplate takes path when that file exists, else relpath
 * beside the map, else the name in the map's folder: a map copied elsewhere without its
 * GeoTIFFs still finds them, one moved with them finds them by relpath) and, being
 * georeferenced, the CRS its
 * geotransform is in: the map's own. In the view the visible ones at half opacity, the
 * others listed hidden (Mapper leaves visible="false" out). */
static void write_templates(writer *wr, const ih_omap_options *opt, const ih_georef *g) {
  char num[32], spec[48];
  snprintf(spec, sizeof spec, "+init=epsg:%d", g->epsg);
  start(wr, "templates");
  snprintf(num, sizeof num, "%zu", opt->ntemplates);
  attr(wr, "count", num);
  attr(wr, "first_front_template", "0");
  for (size_t i = 0; i < opt->ntemplates; i++) {
    const char *rel = opt->templates[i].relpath;
    const char *path = opt->templates[i].path ? opt->templates[i].path : rel;
    const char *slash = strrchr(rel, '/');
    raw(wr, "\n");
    start(wr, "template");
    attr(wr, "type", "GdalTemplate");
    attr(wr, "open", "true");
    attr(wr, "name", slash ? slash + 1 : rel);
    attr(wr, "path", path);
    attr(wr, "relpath", rel);
    attr(wr, "georef", "true");
    text_element(wr, "crs_spec", spec);
    end(wr);
  }
  raw(wr, "\n<defaults use_meters_per_pixel=\"true\" meters_per_pixel=\"0\" dpi=\"0\" scale=\"0\"/>\n");
  end(wr);
  raw(wr, "\n<view>\n<grid color=\"#80646464\" display=\"0\" alignment=\"0\" additional_rotation=\"0\" "
          "unit=\"1\" h_spacing=\"500\" v_spacing=\"500\" h_offset=\"0\" v_offset=\"0\" "
          "snapping_enabled=\"true\"/>\n<map_view zoom=\"1\" position_x=\"0\" position_y=\"0\">"
          "<map opacity=\"1\" visible=\"true\"/>");
  start(wr, "templates");
  attr(wr, "count", num);
  for (size_t i = 0; i < opt->ntemplates; i++) {
    start(wr, "ref");
    snprintf(num, sizeof num, "%zu", i);
    attr(wr, "template", num);
    if (opt->templates[i].visible) attr(wr, "visible", "true");
    attr(wr, "opacity", opt->templates[i].visible ? "0.5" : "1");
    end(wr);
  }
  end(wr); /* templates */
  raw(wr, "</map_view>\n</view>\n");
}

static ih_status write_all(writer *wr, const ih_map *map, const ih_omap_options *opt, ih_error *err) {
  const ih_georef *g = opt->georef;
  const ih_symbol_set *set = opt->symbols;
  char num[32];
  if (wr->ok && xmlTextWriterStartDocument(wr->w, "1.0", "UTF-8", NULL) < 0) wr->ok = 0;
  start(wr, "map");
  attr(wr, "xmlns", MAPPER_NS);
  attr(wr, "version", "9");
  raw(wr, "\n");
  text_element(wr, "notes", opt->notes ? opt->notes : "");
  raw(wr, "\n");
  write_georef(wr, g);
  raw(wr, "\n");

  start(wr, "colors");
  snprintf(num, sizeof num, "%zu", set->ncolors);
  attr(wr, "count", num);
  for (size_t i = 0; i < set->ncolors; i++) {
    raw(wr, "\n");
    raw(wr, set->colors[i]);
  }
  raw(wr, "\n");
  end(wr);
  raw(wr, "\n");

  start(wr, "barrier");
  attr(wr, "version", "6");
  attr(wr, "required", "0.6.0");
  raw(wr, "\n");
  start(wr, "symbols");
  snprintf(num, sizeof num, "%zu", set->nsymbols);
  attr(wr, "count", num);
  if (set->set_id && set->set_id[0]) attr(wr, "id", set->set_id);
  for (size_t i = 0; i < set->nsymbols; i++) {
    raw(wr, "\n");
    raw(wr, set->symbols[i].xml);
  }
  raw(wr, "\n");
  end(wr);
  raw(wr, "\n");

  start(wr, "parts");
  attr(wr, "count", "1");
  attr(wr, "current", "0");
  raw(wr, "\n");
  start(wr, "part");
  attr(wr, "name", "default part");
  start(wr, "objects");
  snprintf(num, sizeof num, "%zu", map->count);
  attr(wr, "count", num);
  raw(wr, "\n");
  ih_sbuf buf = {0};
  ih_symbol_info sym = {0};
  const char *last = NULL;
  ih_status st = IH_OK;
  for (size_t i = 0; i < map->count && !st && wr->ok; i++) {
    const ih_map_object *o = &map->objects[i];
    if (!last || strcmp(last, o->code)) {
      st = ih_symbol_set_find(set, o->code, &sym, err);
      if (st) {
        ih_error_prefix(err, "object %zu: ", i);
        break;
      }
      last = sym.code;
    }
    st = check_object(o, i, &sym, set->name, err);
    if (!st) st = write_object(wr, o, i, &sym, g, &buf, err);
  }
  ih__sbuf_free(&buf);
  if (st) return st;
  end(wr); /* objects */
  end(wr); /* part */
  raw(wr, "\n");
  end(wr); /* parts */
  raw(wr, "\n");

  write_templates(wr, opt, g);
  end(wr); /* barrier */
  raw(wr, "\n");
  end(wr); /* map */
  raw(wr, "\n");
  if (wr->ok && xmlTextWriterEndDocument(wr->w) < 0) wr->ok = 0;
  return IH_OK;
}

ih_status ih_omap_write(const char *path, const ih_map *map, const ih_omap_options *opt,
                        ih_error *err) {
  if (!path || !map || !opt || !opt->georef || !opt->symbols)
    return ih_fail(err, IH_ERR_ARG, "omap: missing map, path, georeferencing or symbol set");
  xmlInitParser();
  ih__temp_file tf; /* the temporary beside it, named and registered as base/output_set.h says */
  ih_status st0 = ih__temp_file_begin(&tf, path, err);
  if (st0) return st0;
  int fd = open(tf.path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    ih_status st = ih_fail(err, IH_ERR_IO, "%s: cannot create a temporary file beside it: %s", path,
                           strerror(errno));
    ih__temp_file_discard(&tf);
    return st;
  }
  FILE *f = fdopen(fd, "wb");
  xmlOutputBufferPtr out = f ? xmlOutputBufferCreateFile(f, NULL) : NULL;
  writer wr = {out ? xmlNewTextWriter(out) : NULL, 1};
  ih_status st = IH_OK;
  if (!wr.w) {
    if (out) xmlOutputBufferClose(out);
    st = ih_fail(err, IH_ERR_NOMEM, "%s: cannot set up the XML writer", path);
  } else {
    st = write_all(&wr, map, opt, err);
    if (!st && wr.ok && xmlTextWriterFlush(wr.w) < 0) wr.ok = 0;
    xmlFreeTextWriter(wr.w); /* closes the output buffer, not the FILE */
  }
  int io_err = !f || ferror(f);
  if (f) {
    if (fflush(f) != 0) io_err = 1;
    if (fclose(f) != 0) io_err = 1;
  } else {
    close(fd);
  }
  if (!st && (!wr.ok || io_err)) st = ih_fail(err, IH_ERR_IO, "%s: write failed: %s", path, strerror(errno));
  if (!st) st = ih__temp_file_commit(&tf, err);
  else ih__temp_file_discard(&tf);
  return st;
}
