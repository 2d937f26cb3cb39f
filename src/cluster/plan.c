/* src/cluster/plan.c: the work units of a region from its files' headers
 * (include/isohyp/cluster.h, ih_plan_build; the layout is docs/cluster.md's).
 *
 * Every input's LAS header (ih_las_open reads the public header block and the (E)VLRs; no
 * point is decoded) gives its bounds, point count and CRS (ih_crs_from_las). The grid is the
 * CRS's: unit (i, j) has the core [i·U, (i+1)·U) × [j·U, (j+1)·U), so the same survey cut
 * into other files gives the same units. A unit exists where some file's bounds meet its
 * core; it needs the files whose bounds meet its extent (core + overlap). Its expected
 * points (points_est) come from the COPC hierarchy where a file has one: every non-empty
 * node's count spread evenly over the node's square within the file's bounds (the octree's
 * deeper nodes place their points to within their cube; the root's sample is spread over
 * the whole file, so no unit inside a file's bounds can be proved empty by the hierarchy);
 * other files spread their header's count over their bounds. Files that
 * overlap each other are fine (each point is read from every file that has it, as
 * `isohyp map` does); gaps give no units or units with fewer files. Files without a CRS
 * (unless --crs), of different CRSs, in a geographic CRS, or with unreadable headers are
 * refused before a unit exists. Units are found per file (the cores its bounds meet), then
 * sorted, so planning is O(units · log units + files · cores per file).
 */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/cluster.h"
#include "isohyp/copc.h"
#include "isohyp/crs.h"
#include "isohyp/dem.h"
#include "isohyp/las.h"
#include "isohyp/smooth.h"

double ih_plan_overlap(const ih_mapmaker_options *o, double res_m) {
  double r = res_m > 0 ? res_m : 1;
  double cells = 2; /* marching squares and the cut */
  ih_method m = o->method.method;
  if (m != IH_METHOD_RAW) cells += ih_smooth_radius(&o->method.smooth);
  if (m == IH_METHOD_NAIVE || m == IH_METHOD_OPTIMIZE) cells += 256; /* one mosaic window */
  double ov = ih_plan_whole_ring(o) + cells * r;
  return ceil(ov / r - 1e-9) * r;
}

double ih_plan_whole_ring(const ih_mapmaker_options *o) {
  double dem = o->dem.overlap + o->dem.margin, knoll = 4 * sqrt(o->carto.knoll_max_area);
  return dem > knoll ? dem : knoll;
}

void ih_plan_free(ih_plan *p) {
  if (!p) return;
  free(p->crs_wkt);
  for (size_t k = 0; k < p->n_options; k++) {
    free(p->options[k].name);
    free(p->options[k].value);
  }
  free(p->options);
  for (size_t k = 0; k < p->n_inputs; k++) free(p->inputs[k].path);
  free(p->inputs);
  for (size_t k = 0; k < p->n_units; k++) {
    free(p->units[k].inputs);
    free(p->units[k].neighbours);
  }
  free(p->units);
  memset(p, 0, sizeof *p);
}

ih_status ih_plan_set_option(ih_plan *p, const char *name, const char *value, ih_error *err) {
  for (size_t k = 0; k < p->n_options; k++)
    if (!strcmp(p->options[k].name, name)) {
      char *v = strdup(value);
      if (!v) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
      free(p->options[k].value);
      p->options[k].value = v;
      return IH_OK;
    }
  ih_plan_option *no = realloc(p->options, (p->n_options + 1) * sizeof *no);
  if (!no) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  p->options = no;
  char *n = strdup(name), *v = strdup(value);
  if (!n || !v) {
    free(n);
    free(v);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  p->options[p->n_options++] = (ih_plan_option){n, v};
  return IH_OK;
}

const char *ih_plan_get_option(const ih_plan *p, const char *name) {
  for (size_t k = 0; k < p->n_options; k++)
    if (!strcmp(p->options[k].name, name)) return p->options[k].value;
  return NULL;
}

size_t ih_plan_wave_count(const ih_plan *p, int w) {
  size_t n = 0;
  for (size_t k = 0; k < p->n_units; k++) n += p->units[k].wave == w;
  return n;
}

size_t ih_plan_wave_unit(const ih_plan *p, int w, size_t k) {
  for (size_t u = 0; u < p->n_units; u++)
    if (p->units[u].wave == w && k-- == 0) return u;
  return (size_t)-1;
}

/* ---- relative paths ---- */

/* path relative to the folder dir (both absolute, normalised by realpath), into out. */
static void relative_to(const char *dir, const char *path, char *out, size_t cap) {
  size_t common = 0, i = 0;
  for (;; i++) { /* the longest common prefix ending at a '/' */
    char a = dir[i], b = path[i];
    if ((a == '/' || a == 0) && (b == '/' || b == 0)) common = i;
    if (a != b || !a || !b) break;
  }
  size_t len = 0;
  out[0] = 0;
  const char *rest = dir + common;
  while (*rest) { /* one ../ per folder of dir beyond the common part */
    if (*rest == '/' && rest[1]) len += (size_t)snprintf(out + len, len < cap ? cap - len : 0, "../");
    rest++;
  }
  const char *tail = path + common + (path[common] == '/');
  if (len < cap) snprintf(out + len, cap - len, "%s", tail);
}

static ih_status stored_path(const char *given, const char *plan_path, char **out, ih_error *err) {
  if (given[0] == '/' || !plan_path) {
    *out = strdup(given);
    return *out ? IH_OK : ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  char dirbuf[4096];
  snprintf(dirbuf, sizeof dirbuf, "%s", plan_path);
  char *slash = strrchr(dirbuf, '/');
  if (slash) *slash = 0;
  else snprintf(dirbuf, sizeof dirbuf, ".");
  char *dabs = realpath(dirbuf, NULL), *pabs = realpath(given, NULL);
  if (!dabs || !pabs) {
    free(dabs);
    free(pabs);
    return ih_fail(err, IH_ERR_IO, "%s: cannot resolve the path (is the plan's folder %s there?)",
                   given, dirbuf);
  }
  char rel[4096];
  relative_to(dabs, pabs, rel, sizeof rel);
  free(dabs);
  free(pabs);
  *out = strdup(rel);
  return *out ? IH_OK : ih_fail(err, IH_ERR_NOMEM, "out of memory");
}

/* ---- the grid ---- */

typedef struct cell {
  int32_t i, j;
} cell;

static int cell_cmp(const void *a, const void *b) { /* (j, i) order */
  const cell *x = a, *y = b;
  if (x->j != y->j) return x->j < y->j ? -1 : 1;
  if (x->i != y->i) return x->i < y->i ? -1 : 1;
  return 0;
}

static ptrdiff_t find_cell(const cell *c, size_t n, int32_t i, int32_t j) {
  cell key = {i, j};
  const cell *f = bsearch(&key, c, n, sizeof *c, cell_cmp);
  return f ? f - c : -1;
}

static int meets(const double *b, const double *box) { /* closed bounds against a half-open box */
  return b[0] < box[2] && b[2] >= box[0] && b[1] < box[3] && b[3] >= box[1];
}

/* The CRS of each distinct set of CRS VLRs, parsed once: a catalogue's files mostly carry
 * the same ones, and building a CRS through PROJ costs more than reading a header. */
typedef struct crs_entry {
  uint8_t *sig;
  size_t len;
  ih_crs *crs; /* owned; NULL: the file has no CRS */
} crs_entry;

static int crs_vlr(const ih_vlr *v) {
  return !strcmp(v->user_id, "LASF_Projection") || (!strcmp(v->user_id, "liblas") && v->record_id == 2112);
}

/* The signature of a header's CRS VLRs (record id, length, payload of each), malloc'd. */
static uint8_t *crs_signature(const ih_las_header *h, size_t *len) {
  size_t n = 1;
  for (size_t k = 0; k < h->vlr_count; k++)
    if (crs_vlr(&h->vlrs[k])) n += 2 + 8 + h->vlrs[k].length;
  uint8_t *s = malloc(n);
  if (!s) return NULL;
  size_t o = 0;
  s[o++] = 1;
  for (size_t k = 0; k < h->vlr_count; k++) {
    const ih_vlr *v = &h->vlrs[k];
    if (!crs_vlr(v)) continue;
    memcpy(s + o, &v->record_id, 2);
    memcpy(s + o + 2, &v->length, 8);
    if (v->length) memcpy(s + o + 10, v->data, v->length);
    o += 10 + v->length;
  }
  *len = o;
  return s;
}

/* ---- points per unit: the COPC hierarchy's counts, else the header's ---- */

/* One share of a file's points: `points` spread evenly over the square sq (a COPC node's
 * xy square, or the file's bounds), clipped to the file's bounds. */
typedef struct share {
  double sq[4];
  double points;
} share;

typedef struct shares {
  share *v;
  size_t n;
} shares;

/* A file's shares: its non-empty COPC nodes (when it has a hierarchy), else its bounds. */
static ih_status file_shares(ih_las_reader *r, const double *b, double points, shares *out, ih_error *err) {
  out->v = NULL;
  out->n = 0;
  ih_copc *c = NULL;
  if (ih_copc_detect(ih_las_get_header(r))) {
    ih_status st = ih_copc_open(r, &c, err);
    if (st) return st;
    size_t nn = ih_copc_node_count(c);
    const ih_copc_node *nd = ih_copc_nodes(c);
    if (!(out->v = malloc((nn ? nn : 1) * sizeof *out->v))) {
      ih_copc_free(c);
      return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    }
    for (size_t k = 0; k < nn; k++)
      if (nd[k].points)
        out->v[out->n++] = (share){{fmax(nd[k].min[0], b[0]), fmax(nd[k].min[1], b[1]), fmin(nd[k].max[0], b[2]),
                                    fmin(nd[k].max[1], b[3])},
                                   (double)nd[k].points};
    ih_copc_free(c);
    return IH_OK;
  }
  if (!(out->v = malloc(sizeof *out->v))) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  out->v[out->n++] = (share){{b[0], b[1], b[2], b[3]}, points};
  return IH_OK;
}

/* The part of a share in the half-open core: by area, or, for a square without area (a
 * file of one line or point), by whether its centre lies in the core. */
static double share_in(const share *s, const double *core) {
  double w = s->sq[2] - s->sq[0], h = s->sq[3] - s->sq[1];
  if (!(w > 0) || !(h > 0)) {
    double cx = 0.5 * (s->sq[0] + s->sq[2]), cy = 0.5 * (s->sq[1] + s->sq[3]);
    return cx >= core[0] && cx < core[2] && cy >= core[1] && cy < core[3] ? s->points : 0;
  }
  double ox = fmin(s->sq[2], core[2]) - fmax(s->sq[0], core[0]), oy = fmin(s->sq[3], core[3]) - fmax(s->sq[1], core[1]);
  return ox > 0 && oy > 0 ? s->points * (ox / w) * (oy / h) : 0;
}

ih_status ih_plan_build(const char *const *paths, size_t n, const ih_plan_options *po,
                        ih_plan *p, ih_error *err) {
  memset(p, 0, sizeof *p);
  if (!n) return ih_fail(err, IH_ERR_ARG, "no input files");
  double U = po->unit > 0 ? po->unit : 1000;
  p->version = IH_PLAN_VERSION;
  p->unit = U;
  ih_crs *plan_crs = NULL, *user = NULL;
  ih_status st = IH_OK;
  if (po->crs && (st = ih_crs_from_user_string(po->crs, &user, err))) return st;
  p->inputs = calloc(n, sizeof *p->inputs);
  if (!p->inputs) {
    ih_crs_free(user);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  shares *sh = calloc(n, sizeof *sh);
  if (!sh) {
    ih_crs_free(user);
    free(p->inputs);
    p->inputs = NULL;
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  const char *first_crs_file = NULL;
  crs_entry *cache = NULL;
  size_t n_cache = 0;
  for (size_t k = 0; k < n && !st; k++) {
    ih_las_reader *r = NULL;
    if ((st = ih_las_open(paths[k], NULL, &r, err))) {
      ih_error_prefix(err, "plan: ");
      break;
    }
    const ih_las_header *h = ih_las_get_header(r);
    ih_plan_input *in = &p->inputs[p->n_inputs++];
    in->bounds[0] = h->min[0], in->bounds[1] = h->min[1];
    in->bounds[2] = h->max[0], in->bounds[3] = h->max[1];
    in->points = h->point_count;
    if (!(in->bounds[2] >= in->bounds[0] && in->bounds[3] >= in->bounds[1]) ||
        !isfinite(in->bounds[0] + in->bounds[1] + in->bounds[2] + in->bounds[3])) {
      st = ih_fail(err, IH_ERR_ARG, "%s: the header's bounds (%g %g .. %g %g) are empty or not finite",
                   paths[k], in->bounds[0], in->bounds[1], in->bounds[2], in->bounds[3]);
    }
    ih_crs *c = NULL;
    if (!st) { /* from the cache, else parsed and cached (the cache owns it) */
      size_t sl = 0;
      uint8_t *sig = crs_signature(h, &sl);
      if (!sig) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      size_t e = 0;
      while (!st && e < n_cache && !(cache[e].len == sl && !memcmp(cache[e].sig, sig, sl))) e++;
      if (!st && e < n_cache) {
        c = cache[e].crs;
        free(sig);
      } else if (!st) {
        crs_entry *nc = realloc(cache, (n_cache + 1) * sizeof *nc);
        if (!nc) {
          free(sig);
          st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        } else {
          cache = nc;
          st = ih_crs_from_las(h, paths[k], &c, NULL, 0, err);
          if (st) free(sig);
          else cache[n_cache++] = (crs_entry){sig, sl, c};
        }
      }
    }
    if (!st && (st = file_shares(r, in->bounds, (double)in->points, &sh[k], err)))
      ih_error_prefix(err, "plan: %s: its COPC hierarchy: ", paths[k]);
    ih_las_close(r);
    if (st) break;
    if (!c && !user) {
      st = ih_fail(err, IH_ERR_CRS, "%s: the file has no CRS: give the CRS of every input with --crs EPSG:nnnn",
                   paths[k]);
      break;
    }
    if (c && !user) {
      if (!plan_crs) {
        plan_crs = c;
        first_crs_file = paths[k];
      } else if (c != plan_crs && !ih_crs_equivalent(plan_crs, c)) {
        st = ih_fail(err, IH_ERR_CRS, "%s: its CRS (%s) differs from that of %s (%s): a plan needs one CRS "
                     "(reproject the files, or give --crs if the headers are wrong)",
                     paths[k], ih_crs_name(c), first_crs_file, ih_crs_name(plan_crs));
      }
    }
    in->epsg = c ? ih_crs_epsg(c) : 0;
    if (!st) st = stored_path(paths[k], po->plan_path, &in->path, err);
  }
  const ih_crs *crs = user ? user : plan_crs;
  if (!st && ih_crs_is_geographic(crs))
    st = ih_fail(err, IH_ERR_CRS, "%s: the CRS %s is geographic: units are laid out in metres, reproject the files",
                 user ? "--crs" : first_crs_file, ih_crs_name(crs));
  /* units, overlaps, rings kept whole and the DEM cell are metres, the cores are the
   * CRS's coordinates: a CRS in feet would get overlaps 3.28 times too short */
  if (!st && fabs(ih_crs_unit_to_metre(crs) - 1.0) > 1e-9)
    st = ih_fail(err, IH_ERR_CRS, "%s: the CRS %s has its coordinates in %s, not metres: work units are laid out in "
                 "metres; reproject the files to a metric CRS (e.g. PDAL's filters.reprojection)",
                 user ? "--crs" : first_crs_file, ih_crs_name(crs), ih_crs_unit_name(crs));
  if (!st) {
    p->epsg = ih_crs_epsg(crs);
    const char *wkt = ih_crs_wkt(crs);
    if (wkt && !(p->crs_wkt = strdup(wkt))) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  ih_crs_free(user);
  for (size_t e = 0; e < n_cache; e++) {
    free(cache[e].sig);
    ih_crs_free(cache[e].crs);
  }
  free(cache);
  if (!st) { /* the DEM cell and the overlap it needs */
    double pts = 0, area = 0;
    for (size_t k = 0; k < p->n_inputs; k++) {
      pts += (double)p->inputs[k].points;
      area += (p->inputs[k].bounds[2] - p->inputs[k].bounds[0]) * (p->inputs[k].bounds[3] - p->inputs[k].bounds[1]);
    }
    p->res = po->res > 0 ? po->res : ih_dem_res_for_density(area > 0 ? pts / area : 0);
    ih_mapmaker_options def;
    ih_mapmaker_options_default(&def);
    p->overlap = ih_plan_overlap(po->map ? po->map : &def, p->res);
    if (p->overlap >= U)
      st = ih_fail(err, IH_ERR_ARG, "the overlap these options need (%g m each side) is not below the unit "
                   "(%g m): give a larger --unit", p->overlap, U);
  }
  if (st) {
    for (size_t k = 0; k < n; k++) free(sh[k].v);
    free(sh);
    ih_plan_free(p);
    return st;
  }

  /* the cores each file's bounds meet */
  cell *cells = NULL;
  size_t nc = 0, cap = 0;
  for (size_t k = 0; k < p->n_inputs && !st; k++) {
    const double *b = p->inputs[k].bounds;
    double ci0 = floor(b[0] / U), ci1 = floor(b[2] / U), cj0 = floor(b[1] / U), cj1 = floor(b[3] / U);
    if (fabs(ci0) > 2e9 || fabs(ci1) > 2e9 || fabs(cj0) > 2e9 || fabs(cj1) > 2e9 ||
        (ci1 - ci0 + 1) * (cj1 - cj0 + 1) > 1e8) {
      st = ih_fail(err, IH_ERR_ARG, "%s: its bounds need more than 10^8 units of %g m", p->inputs[k].path, U);
      break;
    }
    for (double j = cj0; j <= cj1 && !st; j++)
      for (double i = ci0; i <= ci1; i++) {
        if (nc == cap) {
          size_t ncap = cap ? 2 * cap : 1024;
          cell *nw = realloc(cells, ncap * sizeof *nw);
          if (!nw) {
            st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
            break;
          }
          cells = nw;
          cap = ncap;
        }
        cells[nc++] = (cell){(int32_t)i, (int32_t)j};
      }
  }
  if (!st && nc) {
    qsort(cells, nc, sizeof *cells, cell_cmp);
    size_t m = 1;
    for (size_t k = 1; k < nc; k++)
      if (cell_cmp(&cells[k], &cells[m - 1])) cells[m++] = cells[k];
    nc = m;
    p->units = calloc(nc, sizeof *p->units);
    if (!p->units) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  if (!st && !nc) st = ih_fail(err, IH_ERR_ARG, "the inputs' bounds hold no unit");
  /* each unit's files: per file, the units its bounds grown by the overlap meet (counted,
   * then filled, in file order) */
  size_t *count = st ? NULL : calloc(nc, sizeof *count);
  if (!st && !count) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  for (int pass = 0; pass < 2 && !st; pass++) {
    for (size_t k = 0; k < p->n_inputs; k++) {
      const double *b = p->inputs[k].bounds, O = p->overlap;
      int32_t i0 = (int32_t)floor((b[0] - O) / U), i1 = (int32_t)floor((b[2] + O) / U);
      int32_t j0 = (int32_t)floor((b[1] - O) / U), j1 = (int32_t)floor((b[3] + O) / U);
      for (int32_t j = j0; j <= j1; j++)
        for (int32_t i = i0; i <= i1; i++) {
          ptrdiff_t u = find_cell(cells, nc, i, j);
          if (u < 0) continue;
          double ext[4] = {i * U - O, j * U - O, (i + 1) * U + O, (j + 1) * U + O};
          if (!meets(b, ext)) continue;
          if (pass == 0) count[u]++;
          else p->units[u].inputs[p->units[u].n_inputs++] = k;
        }
    }
    if (pass == 0)
      for (size_t u = 0; u < nc && !st; u++)
        if (!(p->units[u].inputs = malloc((count[u] ? count[u] : 1) * sizeof(size_t))))
          st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  free(count);
  for (size_t u = 0; u < nc && !st; u++) {
    ih_plan_unit *un = &p->units[u];
    un->id = u;
    un->i = cells[u].i;
    un->j = cells[u].j;
    snprintf(un->name, sizeof un->name, "%d_%d", (int)un->i, (int)un->j);
    snprintf(un->dir, sizeof un->dir, "units/%s", un->name);
    double O = p->overlap;
    un->core[0] = un->i * U, un->core[1] = un->j * U;
    un->core[2] = (un->i + 1) * U, un->core[3] = (un->j + 1) * U;
    un->extent[0] = un->core[0] - O, un->extent[1] = un->core[1] - O;
    un->extent[2] = un->core[2] + O, un->extent[3] = un->core[3] + O;
    un->wave = (int)(((un->i % 2) + 2) % 2 + 2 * (((un->j % 2) + 2) % 2));
    un->points_est = 0;
    for (size_t k = 0; k < un->n_inputs; k++) {
      const shares *f = &sh[un->inputs[k]];
      for (size_t q = 0; q < f->n; q++) un->points_est += share_in(&f->v[q], un->core);
    }
    un->neighbours = malloc(8 * sizeof(size_t));
    if (!un->neighbours) {
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      break;
    }
    for (int dj = -1; dj <= 1; dj++)
      for (int di = -1; di <= 1; di++) {
        if (!di && !dj) continue;
        ptrdiff_t v = find_cell(cells, nc, un->i + di, un->j + dj);
        if (v >= 0) un->neighbours[un->n_neighbours++] = (size_t)v;
      }
  }
  if (!st) {
    p->n_units = nc;
    p->waves = 4;
  } else if (p->units) {
    for (size_t u = 0; u < nc; u++) {
      free(p->units[u].inputs);
      free(p->units[u].neighbours);
    }
    free(p->units);
    p->units = NULL;
  }
  free(cells);
  for (size_t k = 0; k < n; k++) free(sh[k].v);
  free(sh);
  if (st) ih_plan_free(p);
  return st;
}
