/* src/dem/dem_write.c: writing DEM work units as they finish (see include/isohyp/dem.h):
 * one mosaic GeoTIFF of the tile cores, or one GeoTIFF per tile core plus a VRT.
 * Mosaic: created at begin() from the plan's extent, tiled in 256 × 256 blocks
 * (aligned with the tiles when tile_cells is 256), DEFLATE with the floating-point
 * predictor, NaN nodata; each tile core is written with one RasterIO call; blocks no
 * tile wrote read as nodata. Output goes to a temporary name and is renamed on finish;
 * abort removes it. The temporaries (the mosaic's file; the folder's temporary folder
 * and each tile in it) are named and registered as base/output_set.h says, so that a
 * program's signal handler removes them. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cpl_string.h>
#include <gdal.h>
#include <gdal_utils.h>

#include "base/ih_base.h"
#include "isohyp/dem.h"
#include "base/output_set.h"

struct ih_dem_writer {
  int mosaic;
  char *path;      /* final file (mosaic) or folder (dir) */
  char *tmp;       /* temporary file (mosaic) or temporary folder inside the target (dir) */
  GDALDatasetH ds; /* mosaic */
  GDALRasterBandH band;
  int32_t min_i, max_j;
  int tile_cells;
  char **tiles;    /* dir: file names written into tmp */
  ih__temp **tile_regs; /* dir: each of them registered as a temporary */
  ih__temp *tmp_reg;    /* tmp registered as a temporary */
  size_t n_tiles, cap_tiles;
  char *crs_wkt;
  int begun;
};

static ih_status writer_new(const char *path, int mosaic, ih_dem_writer **out, ih_error *err) {
  ih_dem_writer *w = calloc(1, sizeof *w);
  if (!w) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  w->mosaic = mosaic;
  w->path = strdup(path);
  size_t len = 2 * strlen(path) + 80;
  w->tmp = malloc(len);
  if (!w->path || !w->tmp) {
    ih_dem_writer_abort(w);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  *out = w;
  return IH_OK;
}

ih_status ih_dem_writer_open_mosaic(const char *path, ih_dem_writer **out, ih_error *err) {
  ih_status st = writer_new(path, 1, out, err);
  if (st) return st;
  if ((st = ih__temp_name(path, (*out)->tmp, 2 * strlen(path) + 80, err))) {
    ih_dem_writer_abort(*out);
    *out = NULL;
    return st;
  }
  (*out)->tmp_reg = ih__temp_register((*out)->tmp, 0);
  return IH_OK;
}

ih_status ih_dem_writer_open_dir(const char *dir, ih_dem_writer **out, ih_error *err) {
  if (mkdir(dir, 0777) != 0 && errno != EEXIST)
    return ih_fail(err, IH_ERR_IO, "%s: cannot make the folder: %s", dir, strerror(errno));
  ih_status st = writer_new(dir, 0, out, err);
  if (st) return st;
  char tiles_name[IH_PATH_MAX];
  snprintf(tiles_name, sizeof tiles_name, "%s/%s", dir, IH_DEM_DIR_TEMP_ROOT);
  if ((st = ih__temp_name(tiles_name, (*out)->tmp, 2 * strlen(dir) + 80, err))) {
    ih_dem_writer_abort(*out);
    *out = NULL;
    return st;
  }
  if (mkdir((*out)->tmp, 0777) == 0) (*out)->tmp_reg = ih__temp_register((*out)->tmp, 1);
  else {
    int e = errno;
    ih_dem_writer_abort(*out);
    *out = NULL;
    return ih_fail(err, IH_ERR_IO, "%s: cannot write in the folder: %s", dir, strerror(e));
  }
  return IH_OK;
}

static ih_status begin(void *user, const ih_dem_summary *plan, ih_error *err) {
  ih_dem_writer *w = user;
  w->begun = 1;
  w->tile_cells = plan->tile_cells;
  w->min_i = plan->tile_min_i;
  w->max_j = plan->tile_max_j;
  if (plan->crs_wkt && !(w->crs_wkt = strdup(plan->crs_wkt))) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  if (!w->mosaic) return IH_OK;
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  double T = plan->tile_size_units;
  int nx = (plan->tile_max_i - plan->tile_min_i + 1) * plan->tile_cells;
  int ny = (plan->tile_max_j - plan->tile_min_j + 1) * plan->tile_cells;
  char **opts = NULL;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  opts = CSLSetNameValue(opts, "BLOCKXSIZE", "256");
  opts = CSLSetNameValue(opts, "BLOCKYSIZE", "256");
  opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
  opts = CSLSetNameValue(opts, "PREDICTOR", "3");
  opts = CSLSetNameValue(opts, "BIGTIFF", "IF_SAFER");
  w->ds = GDALCreate(drv, w->tmp, nx, ny, 1, GDT_Float32, opts);
  CSLDestroy(opts);
  if (!w->ds) return ih_fail(err, IH_ERR_IO, "%s: cannot create (GDAL: %s)", w->path, CPLGetLastErrorMsg());
  double gt[6] = {plan->origin_x + plan->tile_min_i * T, plan->res_units, 0,
                  plan->origin_y + (plan->tile_max_j + 1) * T, 0, -plan->res_units};
  GDALSetGeoTransform(w->ds, gt);
  if (plan->crs_wkt) GDALSetProjection(w->ds, plan->crs_wkt);
  w->band = GDALGetRasterBand(w->ds, 1);
  GDALSetRasterNoDataValue(w->band, NAN);
  return IH_OK;
}

static ih_status tile(void *user, const ih_dem_tile *t, ih_error *err) {
  ih_dem_writer *w = user;
  const ih_raster *r = t->raster;
  const float *core = r->z + t->core_y0 * r->nx + t->core_x0;
  int n = (int)t->core_n;
  if (w->mosaic) {
    int xoff = (t->i - w->min_i) * w->tile_cells, yoff = (w->max_j - t->j) * w->tile_cells;
    CPLErr e = GDALRasterIOEx(w->band, GF_Write, xoff, yoff, n, n, (void *)core, n, n, GDT_Float32,
                              sizeof(float), (GSpacing)(sizeof(float) * r->nx), NULL);
    if (e != CE_None)
      return ih_fail(err, IH_ERR_IO, "%s: writing tile %d,%d failed (GDAL: %s)", w->path, (int)t->i,
                     (int)t->j, CPLGetLastErrorMsg());
    return IH_OK;
  }
  ih_raster c = {0};
  ih_status st = ih_raster_alloc(&c, t->core_n, t->core_n, r->x0 + t->core_x0 * r->dx,
                                 r->y0 - t->core_y0 * r->dy, r->dx, r->dy, w->crs_wkt, err);
  if (st) return st;
  for (size_t row = 0; row < t->core_n; row++)
    memcpy(c.z + row * t->core_n, core + row * r->nx, t->core_n * sizeof(float));
  char name[64], full[IH_PATH_MAX];
  snprintf(name, sizeof name, "tile_%d_%d.tif", (int)t->i, (int)t->j);
  snprintf(full, sizeof full, "%s/%s", w->tmp, name);
  if (w->n_tiles == w->cap_tiles) {
    size_t nc = w->cap_tiles ? 2 * w->cap_tiles : 64;
    char **nt = realloc(w->tiles, nc * sizeof *nt);
    ih__temp **nr = nt ? realloc(w->tile_regs, nc * sizeof *nr) : NULL;
    if (nt) w->tiles = nt;
    if (nr) w->tile_regs = nr;
    if (!nr) {
      ih_raster_free(&c);
      return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    }
    w->cap_tiles = nc;
  }
  w->tile_regs[w->n_tiles] = ih__temp_register(full, 0); /* before it exists */
  st = ih_raster_write_geotiff(full, &c, err);
  ih_raster_free(&c);
  if (st) {
    ih__temp_release(w->tile_regs[w->n_tiles]);
    return st;
  }
  if (!(w->tiles[w->n_tiles] = strdup(name))) {
    ih__temp_release(w->tile_regs[w->n_tiles]);
    unlink(full);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  w->n_tiles++;
  return IH_OK;
}

const ih_dem_callbacks ih_dem_writer_callbacks = {begin, tile};

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

ih_status ih_dem_writer_finish(ih_dem_writer *w, ih_error *err) {
  ih_status st = IH_OK;
  if (!w->begun) st = ih_fail(err, IH_ERR_EMPTY, "%s: nothing was gridded", w->path);
  if (!st && w->mosaic) {
    CPLErrorReset();
    GDALClose(w->ds);
    w->ds = NULL;
    if (CPLGetLastErrorType() >= CE_Failure) st = ih_fail(err, IH_ERR_IO, "%s: finishing the GeoTIFF failed", w->path);
    else if (rename(w->tmp, w->path) != 0)
      st = ih_fail(err, IH_ERR_IO, "%s: cannot rename into place: %s", w->path, strerror(errno));
  } else if (!st) {
    qsort(w->tiles, w->n_tiles, sizeof *w->tiles, cmp_str);
    char full[IH_PATH_MAX], dst[IH_PATH_MAX];
    char **paths = calloc(w->n_tiles + 1, sizeof *paths);
    if (!paths) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    for (size_t k = 0; !st && k < w->n_tiles; k++) {
      snprintf(full, sizeof full, "%s/%s", w->tmp, w->tiles[k]);
      snprintf(dst, sizeof dst, "%s/%s", w->path, w->tiles[k]);
      if (rename(full, dst) != 0) st = ih_fail(err, IH_ERR_IO, "%s: cannot move into place: %s", dst, strerror(errno));
      else {
        ih__temp_release(w->tile_regs[k]);
        w->tile_regs[k] = NULL;
      }
      paths[k] = strdup(w->tiles[k]);
    }
    if (!st) {
      /* the VRT names its tiles relative to itself */
      char vrt[IH_PATH_MAX], cwd[IH_PATH_MAX];
      snprintf(vrt, sizeof vrt, "%s/dem.vrt", w->path);
      ih__temp_file vt;
      if ((st = ih__temp_file_begin(&vt, vrt, err))) {
      } else if (!getcwd(cwd, sizeof cwd) || chdir(w->path) != 0) {
        ih__temp_file_discard(&vt);
        st = ih_fail(err, IH_ERR_IO, "%s: cannot enter the folder", w->path);
      } else {
        int usage = 0;
        GDALDatasetH v = GDALBuildVRT(strrchr(vt.path, '/') + 1, (int)w->n_tiles, NULL,
                                      (const char *const *)paths, NULL, &usage);
        CPLErrorReset();
        if (v) GDALClose(v);
        if (!v || CPLGetLastErrorType() >= CE_Failure)
          st = ih_fail(err, IH_ERR_IO, "%s: writing the VRT failed", vrt);
        if (chdir(cwd) != 0 && !st) st = ih_fail(err, IH_ERR_IO, "cannot return to %s", cwd);
        if (!st) st = ih__temp_file_commit(&vt, err);
        else ih__temp_file_discard(&vt);
      }
    }
    for (size_t k = 0; paths && k < w->n_tiles; k++) free(paths[k]);
    free(paths);
    if (rmdir(w->tmp) == 0) {
      ih__temp_release(w->tmp_reg);
      w->tmp_reg = NULL;
    }
  }
  if (!st && w->mosaic) {
    ih__temp_release(w->tmp_reg);
    w->tmp_reg = NULL;
  }
  if (st) {
    ih_dem_writer_abort(w);
    return st;
  }
  for (size_t k = 0; k < w->n_tiles; k++) free(w->tiles[k]);
  free(w->tiles);
  free(w->tile_regs);
  free(w->crs_wkt);
  free(w->path);
  free(w->tmp);
  free(w);
  return IH_OK;
}

void ih_dem_writer_abort(ih_dem_writer *w) {
  if (!w) return;
  if (w->ds) GDALClose(w->ds);
  if (w->tmp) {
    if (w->mosaic) {
      unlink(w->tmp);
    } else {
      char full[IH_PATH_MAX];
      for (size_t k = 0; k < w->n_tiles; k++) {
        snprintf(full, sizeof full, "%s/%s", w->tmp, w->tiles[k]);
        unlink(full);
        ih__temp_release(w->tile_regs[k]);
      }
      rmdir(w->tmp);
    }
  }
  ih__temp_release(w->tmp_reg);
  for (size_t k = 0; k < w->n_tiles; k++) free(w->tiles[k]);
  free(w->tiles);
  free(w->tile_regs);
  free(w->crs_wkt);
  free(w->path);
  free(w->tmp);
  free(w);
}
