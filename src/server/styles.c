/* src/server/styles.c: GET /api/styles (styles.h): the ISOM 2017-2 drawing table of
 * src/map/isom_style.c as JSON, so that the page's layers use the map picture's colours
 * and patterns rather than a copy of them: also each pattern part's turn from magnetic
 * north ("turn_deg") and the symbols' factor at each ISOM scale ("scales"). */
#include "server/styles.h"

#include <math.h>
#include <stdio.h>

#include "map/isom_style.h"
#include "server/json.h"

static void rgb_hex(ih_isom_ink ink, char out[8]) {
  double c[3];
  ih__isom_ink_rgb(ink, c);
  snprintf(out, 8, "#%02x%02x%02x", (unsigned)lround(255 * c[0]), (unsigned)lround(255 * c[1]),
           (unsigned)lround(255 * c[2]));
}

char *styles_json(void) {
  static const char *const kinds[] = {"fill", "line", "stripes", "dots", "tags",
                                      "dot", "ellipse", "u", "v", "slope"};
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_key(&w, "inks");
  json_w_array(&w);
  char hex[8];
  for (int k = 0; k < IH_INKS; k++) {
    json_w_object(&w);
    json_w_kv_str(&w, "name", ih__isom_ink((ih_isom_ink)k)->name);
    rgb_hex((ih_isom_ink)k, hex);
    json_w_kv_str(&w, "rgb", hex);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_key(&w, "styles");
  json_w_array(&w);
  const ih_isom_style *st = NULL;
  size_t n = ih__isom_styles(&st);
  for (size_t k = 0; k < n; k++) {
    json_w_object(&w);
    json_w_kv_str(&w, "code", st[k].code);
    json_w_key(&w, "parts");
    json_w_array(&w);
    for (size_t q = 0; q < st[k].nparts; q++) {
      const ih_isom_part *p = &st[k].parts[q];
      json_w_object(&w);
      json_w_kv_str(&w, "kind", kinds[p->kind]);
      json_w_kv_str(&w, "ink", ih__isom_ink(p->ink)->name);
      rgb_hex(p->ink, hex);
      json_w_kv_str(&w, "rgb", hex);
      json_w_kv_num(&w, "width", p->width);
      json_w_kv_num(&w, "size", p->size);
      json_w_kv_num(&w, "size2", p->size2);
      json_w_kv_num(&w, "spacing", p->spacing);
      json_w_kv_num(&w, "dash", p->dash);
      json_w_kv_num(&w, "gap", p->gap);
      if (p->kind == IH_PART_STRIPES || p->kind == IH_PART_DOTS)
        json_w_kv_num(&w, "turn_deg", ih__isom_pattern_turn_deg(p->kind));
      json_w_object_end(&w);
    }
    json_w_array_end(&w);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_key(&w, "scales");
  json_w_array(&w);
  const ih_isom_scale *sc = NULL;
  for (size_t k = 0, m = ih__isom_scales(&sc); k < m; k++) {
    json_w_object(&w);
    json_w_kv_num(&w, "scale", sc[k].scale);
    json_w_kv_num(&w, "factor", sc[k].factor);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_object_end(&w);
  char *text = json_w_take(&w, NULL);
  json_w_free(&w);
  return text;
}
