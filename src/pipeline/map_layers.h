/* src/pipeline/map_layers.h: two extras of the map run (map_run.c), one file each: the
 * template GeoTIFFs beside the map (map_templates.c; their names, windows and links are
 * also the merge's, src/cluster/merge_rasters.c) and the base map's helper contours
 * (map_basemap.c). Library-private. */
#ifndef IH_PIPELINE_MAP_LAYERS_H
#define IH_PIPELINE_MAP_LAYERS_H

#include "base/ih_base.h"
#include "base/output_set.h"
#include "isohyp/omap.h"
#include "isohyp/raster.h"
#include "isohyp/vegetation.h"

/* The template GeoTIFFs that a map run writes, in the order of the map's template list. */
enum { IH_TPL_HILLSHADE, IH_TPL_SLOPE, IH_TPL_CANOPY, IH_TPL_VEGDENSITY, IH_TPL_COUNT };
#define IH_TPL_ALL ((1u << IH_TPL_COUNT) - 1u)

/* The templates (a bit set of IH_TPL_*) that belong to the map layers `layers` (a bit set
 * of IH_MAP_LAYER_*, omap.h), for `--layers` on an existing map (map_refresh.c): hillshade
 * and slope are pictures of the true DEM, which the contours, cliffs and boulders are made
 * from; canopy height and vegetation density are the vegetation stage's rasters. */
unsigned ih__map_templates_of_layers(unsigned layers);

/* The name of template kind k (IH_TPL_*): "hillshade", "slope", "canopy", "vegdensity". */
const char *ih__map_template_kind(int kind);

/* The file of template kind k: MAP.KIND.tif beside out_omap (MAP: out_omap without its
 * .omap / .xmap extension), or with out_omap NULL, DIR/KIND.tif in the folder dir (a work
 * unit's, src/cluster/unit_run.c, which the merge mosaics, src/cluster/merge_rasters.c).
 * IH_ERR_ARG when it does not fit in size. */
ih_status ih__map_template_path(const char *out_omap, const char *dir, int kind, char *buf, size_t size,
                                ih_error *err);

/* The cells of a north-up grid (north-west corner x0, y0; cells dx by dy; nx by ny) that
 * hold a point of box (minx, miny, maxx, maxy; half-open, [minx, maxx) x [miny, maxy), as
 * a unit's core), or all of them when box is NULL: columns win[0]..win[2) and rows from
 * the north win[1]..win[3), clamped to the grid (empty when win[0] >= win[2] or
 * win[1] >= win[3]). A cell holds [x0 + c dx, x0 + (c + 1) dx) x (y0 - (r + 1) dy,
 * y0 - r dy], the vegetation counters' binning (src/vegetation/veg_rasters.c): a cell
 * that the box only partly covers is in the window, and so is the row just below the
 * box's south edge when that edge is a cell edge (within 1e-6 cells); such a row or
 * column is in both neighbours' windows. One rule for the units' tiles (map_templates.c)
 * and the merge's mosaics (merge_rasters.c, merge.c). */
void ih__grid_window(double x0, double y0, double dx, double dy, size_t nx, size_t ny, const double *box,
                     size_t win[4]);

typedef struct ih__map_templates {
  size_t count;
  char names[IH_TPL_COUNT][IH_PATH_MAX]; /* relative to the map's folder: file names */
  char abs[IH_TPL_COUNT][IH_PATH_MAX];   /* absolute paths of the final files */
  ih_omap_template items[IH_TPL_COUNT];  /* what the .omap links (paths into names) */
} ih__map_templates;

/* Register the templates of out_omap of the set `kinds` (IH_TPL_ALL for a full run) in
 * outs (before the map itself, so that the map that links them is renamed into place last)
 * and write them to their temporaries: hillshade and slope of dem (the true DEM) on its
 * grid; canopy height and vegetation density of veg on its grid when veg has cells (lidar
 * with vegetation). All in the CRS crs_wkt. With out_omap NULL they go to the folder dir
 * (DIR/KIND.tif, a work unit's; t lists them all the same). core (NULL: none): only the
 * cells of each grid that meet the box (ih__grid_window), a kind with none left out.
 * Errors name the final file. */
ih_status ih__map_templates_write(const char *out_omap, const char *dir, const double *core, unsigned kinds,
                                  const ih_raster *dem, const ih_veg_rasters *veg, const char *crs_wkt,
                                  int threads, ih__output_set *outs, ih__map_templates *t, ih_error *err);

/* Add the template GeoTIFF `final` of kind (IH_TPL_*) to t (t->count < IH_TPL_COUNT), as
 * an .omap beside it links it: by its file name and its absolute path, the hillshade
 * visible. */
void ih__map_templates_link(ih__map_templates *t, const char *final, int kind);

/* The base map: contours of dem (its units) at base + k * interval, simplified by
 * simplify (its units, 0: none), added to map as 101.2 lines and rings. *count: lines
 * added. */
ih_status ih__map_basemap(const ih_raster *dem, double interval, double base, double simplify,
                          ih_map *map, size_t *count, ih_error *err);

#endif
