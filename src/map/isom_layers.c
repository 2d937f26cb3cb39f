/* src/map/isom_layers.c: which layer of an isohyp map each ISOM 2017-2 symbol belongs to
 * (include/isohyp/omap.h, ih_map_layer_of): the one table that `isohyp map --layers`
 * (src/pipeline/map_refresh.c) uses to tell the objects it regenerates from those it
 * keeps, beside the symbol set the codes come from (src/map/isom.c).
 *
 * A code is in one layer only. The layers follow the stages that make the objects
 * (include/isohyp/mapmaker.h): contours and their cartography (src/carto), vegetation
 * (src/vegetation), water (src/water), cliffs and boulders (src/relief), buildings
 * (src/buildings), the user's vector lines (src/vector), magnetic north lines and the
 * base map's helper contours. The vector stage's buildings (521) and water (301) are in
 * the buildings and water layers: they replace the lidar's there (design.md, "Vector
 * data"), so they are regenerated with them. Codes that no stage writes (112 pit, 302,
 * hand-drawn symbols of a user's set) belong to no layer: such objects are always kept. */
#include <string.h>

#include "isohyp/omap.h"

const char *const ih_map_layer_names[IH_MAP_LAYER_COUNT + 1] = {
    "contours", "vegetation", "water", "cliffs", "buildings", "boulders", "vector", "north", "basemap", NULL};

static const struct {
  const char *code;
  int layer;
} table[] = {
    {"101", IH_MAP_LAYER_CONTOURS},   {"101.1", IH_MAP_LAYER_CONTOURS}, {"102", IH_MAP_LAYER_CONTOURS},
    {"103", IH_MAP_LAYER_CONTOURS},   {"103.1", IH_MAP_LAYER_CONTOURS}, {"109", IH_MAP_LAYER_CONTOURS},
    {"110", IH_MAP_LAYER_CONTOURS},   {"111", IH_MAP_LAYER_CONTOURS},
    {"401", IH_MAP_LAYER_VEGETATION}, {"402", IH_MAP_LAYER_VEGETATION}, {"403", IH_MAP_LAYER_VEGETATION},
    {"404", IH_MAP_LAYER_VEGETATION}, {"405", IH_MAP_LAYER_VEGETATION}, {"406", IH_MAP_LAYER_VEGETATION},
    {"407", IH_MAP_LAYER_VEGETATION}, {"408", IH_MAP_LAYER_VEGETATION}, {"409", IH_MAP_LAYER_VEGETATION},
    {"410", IH_MAP_LAYER_VEGETATION},
    {"301", IH_MAP_LAYER_WATER},      {"302", IH_MAP_LAYER_WATER}, /* the intensity filter may write it */
    {"201", IH_MAP_LAYER_CLIFFS},     {"202", IH_MAP_LAYER_CLIFFS},
    {"521", IH_MAP_LAYER_BUILDINGS},
    {"204", IH_MAP_LAYER_BOULDERS},   {"205", IH_MAP_LAYER_BOULDERS},
    {"304", IH_MAP_LAYER_VECTOR},     {"305", IH_MAP_LAYER_VECTOR},     {"306", IH_MAP_LAYER_VECTOR},
    {"502", IH_MAP_LAYER_VECTOR},     {"503", IH_MAP_LAYER_VECTOR},     {"504", IH_MAP_LAYER_VECTOR},
    {"505", IH_MAP_LAYER_VECTOR},     {"506", IH_MAP_LAYER_VECTOR},     {"507", IH_MAP_LAYER_VECTOR},
    {"508", IH_MAP_LAYER_VECTOR},     {"509", IH_MAP_LAYER_VECTOR},     {"510", IH_MAP_LAYER_VECTOR},
    {"511", IH_MAP_LAYER_VECTOR},     {"516", IH_MAP_LAYER_VECTOR},
    {"601", IH_MAP_LAYER_NORTH},
    {"101.2", IH_MAP_LAYER_BASEMAP},
};

int ih_map_layer_of(const char *code) {
  if (!code) return -1;
  for (size_t k = 0; k < sizeof table / sizeof *table; k++)
    if (!strcmp(table[k].code, code)) return table[k].layer;
  return -1;
}

const char *ih_map_layer_name(int layer) {
  return layer >= 0 && layer < IH_MAP_LAYER_COUNT ? ih_map_layer_names[layer] : NULL;
}
