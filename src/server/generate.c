/* src/server/generate.c: the Generate step (generate.h): the map pipeline on the chosen
 * inputs into a private folder under OUT, then renamed into OUT. */
#define _DEFAULT_SOURCE
#include "isohyp/parallel.h"
#include "server/generate.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "isohyp/crs.h"
#include "isohyp/mapmaker.h"
#include "server/json.h"
#include "server/outdir.h"

void generate_request_free(void *p) {
  generate_request *r = p;
  if (!r) return;
  if (r->slot && r->ticket) generate_slot_release(r->slot, r->ticket);
  for (size_t i = 0; i < r->n; i++) free(r->inputs[i]);
  free(r->inputs);
  free(r->crs);
  generate_area_free(r->area);
  free(r->out_dir);
  free(r->name);
  free(r->command);
  free(r);
}

uint64_t generate_slot_take(generate_slot *s) {
  pthread_mutex_lock(&s->mu);
  uint64_t t = 0;
  if (!s->busy) t = s->busy = ++s->next;
  pthread_mutex_unlock(&s->mu);
  return t;
}

void generate_slot_release(generate_slot *s, uint64_t ticket) {
  pthread_mutex_lock(&s->mu);
  if (s->busy == ticket) s->busy = 0;
  pthread_mutex_unlock(&s->mu);
}

int generate_name_ok(const char *name, char *out, char *msg, size_t size) {
  size_t n = name ? strlen(name) : 0;
  if (n > 5 && !strcmp(name + n - 5, ".omap")) n -= 5;
  int ok = n >= 1 && n <= GENERATE_NAME_MAX && name[0] != '.' && name[0] != '-';
  for (size_t k = 0; ok && k < n; k++) {
    char c = name[k];
    ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '_' || c == '.';
  }
  if (ok && n == 4 && !strncmp(name, "area", 4)) {
    snprintf(msg, size, "the name \"area\" is taken by the area polygon (area.geojson): choose "
                        "another");
    return -1;
  }
  if (!ok) {
    snprintf(msg, size,
             "the map name must be 1 to %d letters, digits, '-', '_' or '.' (not first): it "
             "becomes NAME.omap in the output folder, never a path",
             GENERATE_NAME_MAX);
    return -1;
  }
  memcpy(out, name, n);
  out[n] = '\0';
  return 0;
}

/* ---- the area in the inputs' CRS ---- */

void generate_area_free(generate_area *a) {
  if (!a) return;
  free(a->xy);
  free(a->ring_n);
  free(a);
}

/* v as written to NAME.area.geojson (4 decimals, 0.1 mm in a metric CRS), read back: the
 * area in memory is the one in the file, to the bit. */
static double as_written(double v) {
  char b[400];
  int n = snprintf(b, sizeof b, "%.4f", v);
  return n > 0 && (size_t)n < sizeof b ? strtod(b, NULL) : v;
}

/* A ring of n lon/lat points (open: the last is not the first again). */
typedef struct lonlat_ring {
  double *x, *y;
  size_t n, cap;
} lonlat_ring;

static int ring_push(lonlat_ring *r, double x, double y) {
  if (r->n == r->cap) {
    size_t cap = r->cap ? 2 * r->cap : 64;
    double *nx = realloc(r->x, cap * sizeof *nx);
    if (nx) r->x = nx;
    double *ny = nx ? realloc(r->y, cap * sizeof *ny) : NULL;
    if (ny) r->y = ny;
    if (!nx || !ny) return -1;
    r->cap = cap;
  }
  r->x[r->n] = x, r->y[r->n] = y, r->n++;
  return 0;
}

/* Sutherland–Hodgman: the ring clipped to the half plane of one side of box (side 0..3:
 * x >= box[0], y >= box[1], x <= box[2], y <= box[3]), from *r into *out. */
static int clip_side(const lonlat_ring *r, int side, const double box[4], lonlat_ring *out) {
  out->n = 0;
  const int ax = side % 2; /* 0: x, 1: y */
  const double lim = box[side];
#define IN(k) (side < 2 ? (ax ? r->y[k] : r->x[k]) >= lim : (ax ? r->y[k] : r->x[k]) <= lim)
  for (size_t k = 0; k < r->n; k++) {
    size_t j = (k + r->n - 1) % r->n; /* the previous point */
    int in_k = IN(k), in_j = IN(j);
    if (in_k != in_j) { /* the edge j -> k crosses the line */
      double vj = ax ? r->y[j] : r->x[j], vk = ax ? r->y[k] : r->x[k];
      double t = (lim - vj) / (vk - vj);
      double x = ax ? r->x[j] + t * (r->x[k] - r->x[j]) : lim;
      double y = ax ? lim : r->y[j] + t * (r->y[k] - r->y[j]);
      if (ring_push(out, x, y)) return -1;
    }
    if (in_k && ring_push(out, r->x[k], r->y[k])) return -1;
  }
#undef IN
  return 0;
}

/* The box around the data (ext in the data's CRS) in lon/lat: its outline, 64 points a
 * side, to EPSG:4326, and a margin of a tenth of its size (at least 0.001°) for the bend
 * of the lines between them. */
static ih_status data_box_lonlat(ih_crs_transformer *back, const double ext[4], double box[4],
                                 ih_error *err) {
  enum { SIDE = 64 };
  double x[4 * SIDE], y[4 * SIDE];
  for (int k = 0; k < SIDE; k++) {
    double t = (double)k / SIDE;
    x[k] = ext[0] + t * (ext[2] - ext[0]), y[k] = ext[1];
    x[SIDE + k] = ext[2], y[SIDE + k] = ext[1] + t * (ext[3] - ext[1]);
    x[2 * SIDE + k] = ext[2] - t * (ext[2] - ext[0]), y[2 * SIDE + k] = ext[3];
    x[3 * SIDE + k] = ext[0], y[3 * SIDE + k] = ext[3] - t * (ext[3] - ext[1]);
  }
  ih_status st = ih_crs_transformer_apply(back, x, y, 4 * SIDE, err);
  if (st) return ih_error_prefix(err, "area: the data's bounds in longitude and latitude: "), st;
  box[0] = box[1] = INFINITY, box[2] = box[3] = -INFINITY;
  for (int k = 0; k < 4 * SIDE; k++) {
    box[0] = fmin(box[0], x[k]), box[1] = fmin(box[1], y[k]);
    box[2] = fmax(box[2], x[k]), box[3] = fmax(box[3], y[k]);
  }
  double mx = fmax(0.1 * (box[2] - box[0]), 1e-3), my = fmax(0.1 * (box[3] - box[1]), 1e-3);
  box[0] = fmax(box[0] - mx, -180), box[2] = fmin(box[2] + mx, 180);
  box[1] = fmax(box[1] - my, -90), box[3] = fmin(box[3] + my, 90);
  return IH_OK;
}

/* Split every edge of the ring (in lon/lat) into pieces of at most `step` degrees, at most
 * AREA_EDGE_PIECES to an edge, so that the reprojected ring follows the edges drawn and
 * not only their corners. */
#define AREA_EDGE_PIECES 256
static int densify(const lonlat_ring *r, double step, lonlat_ring *out) {
  out->n = 0;
  for (size_t k = 0; k < r->n; k++) {
    size_t j = (k + 1) % r->n;
    double dx = r->x[j] - r->x[k], dy = r->y[j] - r->y[k];
    double len = sqrt(dx * dx + dy * dy);
    size_t pieces = step > 0 ? (size_t)ceil(len / step) : 1;
    if (pieces < 1) pieces = 1;
    if (pieces > AREA_EDGE_PIECES) pieces = AREA_EDGE_PIECES;
    for (size_t p = 0; p < pieces; p++)
      if (ring_push(out, r->x[k] + dx * p / pieces, r->y[k] + dy * p / pieces)) return -1;
  }
  return 0;
}

ih_status generate_area_to_crs(const char *feature, const char *wkt, const double *data_ext,
                               generate_area **out, ih_error *err) {
  *out = NULL;
  json_doc d;
  char msg[200];
  if (json_parse(feature, strlen(feature), NULL, &d, msg, sizeof msg))
    return ih_fail(err, IH_ERR_FORMAT, "area: %s", msg);
  const json_node *g = json_get(&d, json_root(&d), "geometry");
  const json_node *rings = g ? json_get(&d, g, "coordinates") : NULL;
  if (!rings || rings->type != JSON_ARRAY) {
    json_doc_free(&d);
    return ih_fail(err, IH_ERR_FORMAT, "area: not a Polygon Feature");
  }
  generate_area *a = calloc(1, sizeof *a);
  ih_crs *wgs = NULL, *dst = NULL;
  ih_crs_transformer *tr = NULL, *back = NULL;
  ih_status st = IH_OK;
  if (!a || !(a->ring_n = calloc(rings->count ? rings->count : 1, sizeof *a->ring_n)))
    st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  if (!st) st = ih_crs_from_user_string("EPSG:4326", &wgs, err);
  if (!st) st = ih_crs_from_user_string(wkt, &dst, err);
  if (!st) st = ih_crs_transformer_new(wgs, dst, &tr, err);
  double box[4] = {-180, -90, 180, 90};
  if (!st && data_ext) st = ih_crs_transformer_new(dst, wgs, &back, err);
  if (!st && data_ext) st = data_box_lonlat(back, data_ext, box, err);
  const double step = fmax(box[2] - box[0], box[3] - box[1]) / 256;
  lonlat_ring ring = {0}, tmp = {0};
  size_t at = 0, cap = 0;
  if (!st) {
    a->bbox[0] = a->bbox[1] = INFINITY;
    a->bbox[2] = a->bbox[3] = -INFINITY;
  }
  /* each ring: clipped to the box around the data (a ring that falls outside is left out:
   * when it is the outline, the area is empty), densified, reprojected */
  int first = 1;
  for (const json_node *r = json_first(&d, rings); r && !st; r = json_next(&d, r), first = 0) {
    ring.n = 0;
    for (const json_node *p = json_first(&d, r); p && !st; p = json_next(&d, p)) {
      const json_node *u = json_first(&d, p), *v = u ? json_next(&d, u) : NULL;
      if (ring_push(&ring, u ? u->num : NAN, v ? v->num : NAN))
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    }
    if (ring.n > 1 && ring.x[0] == ring.x[ring.n - 1] && ring.y[0] == ring.y[ring.n - 1]) ring.n--;
    for (int side = 0; side < 4 && !st; side++) {
      if (clip_side(&ring, side, box, &tmp)) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      lonlat_ring sw = ring;
      ring = tmp, tmp = sw;
    }
    if (!st && ring.n < 3) {
      if (first) break; /* the outline is outside the data: no area */
      continue;
    }
    if (!st && densify(&ring, step, &tmp)) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    if (st) break;
    size_t n = tmp.n + 1; /* closed again */
    if (ring_push(&tmp, tmp.x[0], tmp.y[0])) {
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      break;
    }
    st = ih_crs_transformer_apply(tr, tmp.x, tmp.y, n, err);
    if (st) {
      ih_error_prefix(err, "area: reprojecting to the data's CRS: ");
      break;
    }
    if (at + n > cap) {
      size_t nc = 2 * (at + n);
      double *nxy = realloc(a->xy, 2 * nc * sizeof *nxy);
      if (!nxy) {
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        break;
      }
      a->xy = nxy, cap = nc;
    }
    for (size_t v = 0; v < n; v++) {
      if (!isfinite(tmp.x[v]) || !isfinite(tmp.y[v])) {
        st = ih_fail(err, IH_ERR_CRS, "area: a corner has no place in the data's CRS");
        break;
      }
      double px = as_written(tmp.x[v]), py = as_written(tmp.y[v]);
      a->xy[2 * (at + v)] = px, a->xy[2 * (at + v) + 1] = py;
      if (px < a->bbox[0]) a->bbox[0] = px;
      if (py < a->bbox[1]) a->bbox[1] = py;
      if (px > a->bbox[2]) a->bbox[2] = px;
      if (py > a->bbox[3]) a->bbox[3] = py;
    }
    at += n;
    a->ring_n[a->rings++] = n;
  }
  free(ring.x), free(ring.y), free(tmp.x), free(tmp.y);
  ih_crs_transformer_free(tr);
  ih_crs_transformer_free(back);
  ih_crs_free(wgs);
  ih_crs_free(dst);
  json_doc_free(&d);
  if (!st && !a->xy && !(a->xy = malloc(2 * sizeof *a->xy)))
    st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  if (st) {
    generate_area_free(a);
    return st;
  }
  *out = a;
  return IH_OK;
}

char *generate_area_geojson(const generate_area *a) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "type", "FeatureCollection");
  json_w_key(&w, "features");
  json_w_array(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "type", "Feature");
  json_w_key(&w, "properties");
  json_w_object(&w);
  json_w_object_end(&w);
  json_w_key(&w, "geometry");
  json_w_object(&w);
  json_w_kv_str(&w, "type", "Polygon");
  json_w_key(&w, "coordinates");
  json_w_array(&w);
  const double *xy = a->xy;
  for (size_t r = 0; r < a->rings; r++) {
    json_w_array(&w);
    for (size_t v = 0; v < a->ring_n[r]; v++, xy += 2) {
      json_w_array(&w);
      json_w_fixed(&w, xy[0], 4);
      json_w_fixed(&w, xy[1], 4);
      json_w_array_end(&w);
    }
    json_w_array_end(&w);
  }
  json_w_array_end(&w);
  json_w_object_end(&w);
  json_w_object_end(&w);
  json_w_array_end(&w);
  json_w_object_end(&w);
  char *text = json_w_take(&w, NULL);
  json_w_free(&w);
  return text;
}

ih_dem_area_shape generate_area_shape(const generate_area *a) {
  return (ih_dem_area_shape){.kind = IH_DEM_AREA_POLYGON, .xy = a->xy, .ring_n = a->ring_n,
                             .rings = a->rings, .name = "the area"};
}

/* ---- the run ---- */

typedef struct gen_progress {
  serve_job *job;
  double t0, last;
  ih_method method; /* for the stage names (ih_mapmaker_stage_at) */
  pthread_mutex_t mu; /* the pipeline may report from its worker threads */
} gen_progress;


static int on_progress(void *user, uint64_t done, uint64_t total) {
  gen_progress *p = user;
  if (job_stale(p->job)) return 1;
  double t = ih_now_seconds();
  pthread_mutex_lock(&p->mu);
  int skip = done < total && t - p->last < 0.2;
  if (!skip) p->last = t;
  pthread_mutex_unlock(&p->mu);
  if (skip) return 0;
  double el = t - p->t0;
  uint64_t pm = total ? done * 1000 / total : 0;
  char data[256], eta[32] = "null";
  if (pm >= 20 && pm < 1000) snprintf(eta, sizeof eta, "%.1f", el * (1000 - pm) / pm);
  if (pm >= 1000) snprintf(eta, sizeof eta, "0");
  snprintf(data, sizeof data,
           "{\"stage\":\"%s\",\"done\":%llu,\"total\":1000,\"elapsed_s\":%.1f,\"eta_s\":%s}",
           ih_mapmaker_stage_at(p->method, pm), (unsigned long long)pm, el, eta);
  job_event(p->job, "progress", data);
  return 0;
}

static void today(double *year) {
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  ih_error e;
  if (ih_decimal_year(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, year, &e)) *year = 2025.0;
}

const char *const generate_file_ext[GENERATE_FILES] = {"omap", "png", "geojson", "tif",
                                                        "area.geojson", "hillshade.tif",
                                                        "slope.tif", "canopy.tif",
                                                        "vegdensity.tif"};

int generate_wants(const generate_request *r, generate_file k) {
  switch (k) {
    case GENERATE_OMAP: return 1;
    case GENERATE_PNG: return r->png;
    case GENERATE_GEOJSON: return r->geojson;
    case GENERATE_DEM: return r->dem;
    case GENERATE_AREA: return r->area != NULL;
    case GENERATE_HILLSHADE:
    case GENERATE_SLOPE:
    case GENERATE_CANOPY:
    case GENERATE_VEGDENSITY:
      return r->opt.templates && (!r->ran || (size_t)(k - GENERATE_HILLSHADE) < r->templates);
    default: return 0;
  }
}

/* Where a run writes: its private folder (its name in OUT, and its path), each file's name
 * there (relative to OUT, and as a path for the pipeline) and in OUT. */
typedef struct gen_paths {
  char dir[GENERATE_NAME_MAX + 64];
  char tmpdir[4400];
  char rel[GENERATE_FILES][2 * GENERATE_NAME_MAX + 96];
  char tmp[GENERATE_FILES][4600], dst[GENERATE_FILES][4400];
  char name[GENERATE_FILES][GENERATE_NAME_MAX + 16];
} gen_paths;

/* The private folder, made exclusively (mkdirat: a name that exists, a link included, is
 * never reused) as OUT/.NAME.partial-PID-RANDOM, mode 0700, and the paths in it. */
static ih_status gen_make_private(const generate_request *req, gen_paths *p, ih_error *err) {
  int e = EEXIST;
  for (int attempt = 0; attempt < 16 && e == EEXIST; attempt++) {
    char hex[9];
    outdir_random_hex(hex, 8);
    snprintf(p->dir, sizeof p->dir, ".%s%s%ld-%s", req->name, GENERATE_PARTIAL, (long)getpid(),
             hex);
    e = mkdirat(req->out_fd, p->dir, 0700) ? errno : 0;
  }
  snprintf(p->tmpdir, sizeof p->tmpdir, "%s/%s", req->out_dir, p->dir);
  if (e) return ih_fail(err, IH_ERR_IO, "%s: %s", p->tmpdir, strerror(e));
  for (int k = 0; k < GENERATE_FILES; k++) {
    snprintf(p->name[k], sizeof p->name[k], "%s.%s", req->name, generate_file_ext[k]);
    snprintf(p->rel[k], sizeof p->rel[k], "%s/%s", p->dir, p->name[k]);
    snprintf(p->tmp[k], sizeof p->tmp[k], "%s/%s", p->tmpdir, p->name[k]);
    snprintf(p->dst[k], sizeof p->dst[k], "%s/%s", req->out_dir, p->name[k]);
  }
  return IH_OK;
}

/* Is pid a process that runs (or one we may not signal)? */
static int pid_alive(long pid) {
  if (pid <= 0 || pid == (long)getpid()) return 0; /* ours are made after the sweep */
  return kill((pid_t)pid, 0) == 0 || errno == EPERM;
}

/* Is entry a private folder of a Generate run (".NAME.partial-PID-HEX8", or
 * ".NAME.partial-JOB" of the servers before this one), and is its server gone? */
static int stale_partial(const char *entry) {
  const char *at = strstr(entry, GENERATE_PARTIAL), *next;
  while (at && (next = strstr(at + 1, GENERATE_PARTIAL))) at = next;
  if (entry[0] != '.' || !at) return 0;
  char base[GENERATE_NAME_MAX + 8], ok[GENERATE_NAME_MAX + 1], msg[200];
  size_t n = (size_t)(at - entry) - 1;
  if (n < 1 || n > GENERATE_NAME_MAX) return 0;
  memcpy(base, entry + 1, n);
  base[n] = '\0';
  if (generate_name_ok(base, ok, msg, sizeof msg) || strcmp(ok, base)) return 0;
  const char *r = at + strlen(GENERATE_PARTIAL);
  size_t digits = strspn(r, "0123456789");
  if (digits < 1 || digits > 18) return 0;
  if (!r[digits]) return 1; /* a job id: an older server, which cannot be running still */
  if (r[digits] != '-' || strlen(r + digits + 1) != 8 ||
      strspn(r + digits + 1, "0123456789abcdef") != 8)
    return 0;
  return !pid_alive(strtol(r, NULL, 10));
}

int generate_sweep_partials(int out_fd) {
  int dup_fd = openat(out_fd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  DIR *d = dup_fd >= 0 ? fdopendir(dup_fd) : NULL;
  if (!d) {
    if (dup_fd >= 0) close(dup_fd);
    return 0;
  }
  int swept = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    struct stat sb;
    if (!stale_partial(e->d_name) || fstatat(out_fd, e->d_name, &sb, AT_SYMLINK_NOFOLLOW) ||
        !S_ISDIR(sb.st_mode))
      continue;
    if (outdir_remove_tree(out_fd, e->d_name) == 0) swept++;
  }
  closedir(d);
  return swept;
}

/* The map pipeline's options: the table's parameters, the inputs' CRS, the area in
 * memory, the magnetic model and the files, written into the private folder. */
static ih_status gen_options(const generate_request *req, const gen_paths *p, ih_mapmaker_options *o,
                             ih_error *err) {
  ih_mapmaker_options_default(o);
  ih_status st = ih_params_apply(&req->opt, o, err);
  if (st) return st;
  o->dem.threads = req->threads;
  o->dem.crs = req->crs;
  if (req->area) o->dem.area = generate_area_shape(req->area);
  o->wmm = req->wmm;
  o->declination = req->declination;
  today(&o->decimal_year);
  o->out_omap = p->tmp[GENERATE_OMAP];
  o->out_png = req->png ? p->tmp[GENERATE_PNG] : NULL;
  o->out_geojson = req->geojson ? p->tmp[GENERATE_GEOJSON] : NULL;
  o->out_dem = req->dem ? p->tmp[GENERATE_DEM] : NULL;
  o->png_hillshade = 1;
  o->png_dpi = 150;
  return IH_OK;
}

/* The area in the data's CRS, kept beside the map (NAME.area.geojson) for the command
 * line shown. */
static ih_status gen_write_area(const generate_request *req, const gen_paths *p, ih_error *err) {
  if (!req->area) return IH_OK;
  char *text = generate_area_geojson(req->area);
  if (!text) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  ih_status st = outdir_write_new(req->out_fd, p->rel[GENERATE_AREA], text, p->tmp[GENERATE_AREA],
                                  err);
  free(text);
  return st;
}

/* Does OUT hold name (a link counts, dangling or not)? */
static int out_has(int out_fd, const char *name) {
  struct stat sb;
  return fstatat(out_fd, name, &sb, AT_SYMLINK_NOFOLLOW) == 0;
}

/* Into place: only when every file is there, and nothing is overwritten unasked. Without
 * overwrite each file is linked into OUT (linkat fails on any name that exists, a link
 * included) and the ones placed are taken back when one fails; with it, renameat
 * replaces what is there (a link is replaced, never written through). */
static ih_status gen_move_into_place(const generate_request *req, const gen_paths *p,
                                     ih_error *err) {
  const int fd = req->out_fd;
  for (int k = 0; k < GENERATE_FILES; k++)
    if (generate_wants(req, k) && !req->overwrite && out_has(fd, p->name[k]))
      return ih_fail(err, IH_ERR_IO, "%s exists (written meanwhile): nothing was replaced",
                     p->dst[k]);
  for (int k = 0; k < GENERATE_FILES; k++) {
    if (!generate_wants(req, k)) continue;
    int bad = 0;
    if (req->overwrite) {
      bad = renameat(fd, p->rel[k], fd, p->name[k]) != 0;
    } else if (linkat(fd, p->rel[k], fd, p->name[k], 0)) {
      bad = errno == EEXIST || out_has(fd, p->name[k]) ||
            renameat(fd, p->rel[k], fd, p->name[k]) != 0; /* no hard links here */
      if (!bad) continue;
    }
    if (!bad) continue;
    ih_fail(err, IH_ERR_IO, "%s: cannot move into place: %s", p->dst[k], strerror(errno));
    for (int j = 0; j < k && !req->overwrite; j++) /* take back the ones placed */
      if (generate_wants(req, j)) unlinkat(fd, p->name[j], 0);
    return IH_ERR_IO;
  }
  return IH_OK;
}

/* The "result" event: the files written and the map's summary. */
static char *gen_result_json(const generate_request *req, const gen_paths *p,
                             const ih_mapmaker_options *o, const ih_mapmaker_summary *s, double secs) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_key(&w, "files");
  json_w_array(&w);
  for (int k = 0; k < GENERATE_FILES; k++) {
    if (!generate_wants(req, k)) continue;
    struct stat sb;
    json_w_object(&w);
    json_w_kv_str(&w, "name", strrchr(p->dst[k], '/') + 1);
    json_w_kv_str(&w, "path", p->dst[k]);
    json_w_kv_int(&w, "bytes", fstatat(req->out_fd, p->name[k], &sb, AT_SYMLINK_NOFOLLOW)
                                   ? -1 : (long long)sb.st_size);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_kv_str(&w, "method", ih_method_name(o->method.method));
  json_w_kv_int(&w, "epsg", s->epsg);
  json_w_kv_int(&w, "scale", o->scale);
  static const char *const counts[] = {"contours", "index_contours", "knolls", "elongated_knolls",
                                       "depressions", "slope_lines", "form_lines", "objects"};
  const size_t vals[] = {s->contours, s->index_contours, s->knolls, s->elongated_knolls,
                         s->depressions, s->slope_lines, s->form_lines, s->objects};
  for (int k = 0; k < 8; k++) json_w_kv_int(&w, counts[k], (long long)vals[k]);
  json_w_kv_fixed(&w, "declination", s->declination, 3);
  json_w_kv_fixed(&w, "grivation", s->grivation, 3);
  json_w_kv_fixed(&w, "seconds", secs, 2);
  json_w_kv_str(&w, "warnings", s->dem.warnings);
  json_w_kv_str(&w, "command", req->command);
  json_w_object_end(&w);
  char *text = json_w_take(&w, NULL);
  json_w_free(&w);
  return text;
}

/* The run is over: free the slot before the last event, so that a client that read it
 * may start the next map at once. */
static void gen_release(generate_request *req) {
  if (req->slot && req->ticket) generate_slot_release(req->slot, req->ticket);
  req->ticket = 0;
}

void generate_run(serve_job *job, void *arg) {
  generate_request *req = arg;
  ih_error err = {0};
  gen_paths p;
  ih_mapmaker_options o;
  ih_status st = gen_make_private(req, &p, &err);
  if (!st && (st = gen_options(req, &p, &o, &err))) outdir_remove_tree(req->out_fd, p.dir);
  if (st) {
    gen_release(req);
    job_send_error(job, &err);
    return;
  }
  gen_progress gp = {.job = job, .t0 = ih_now_seconds(), .last = 0, .method = o.method.method};
  pthread_mutex_init(&gp.mu, NULL);
  o.progress = (ih_progress){on_progress, &gp};
  job_stage(job, "starting");
  ih_mapmaker_summary s;
  memset(&s, 0, sizeof s);
  st = gen_write_area(req, &p, &err);
  if (!st) st = ih_mapmaker_run((const char *const *)req->inputs, req->n, &o, &s, &err);
  req->ran = 1;
  req->templates = s.templates;
  if (!st && job_stale(job)) st = ih_fail(&err, IH_ERR_CANCELLED, "cancelled");
  if (!st) st = gen_move_into_place(req, &p, &err);
  outdir_remove_tree(req->out_fd, p.dir);
  pthread_mutex_destroy(&gp.mu);
  double secs = ih_now_seconds() - gp.t0;
  if (st) {
    gen_release(req);
    if (st != IH_ERR_CANCELLED && !job_stale(job)) job_send_error(job, &err);
    ih_mapmaker_summary_free(&s);
    return;
  }
  char *text = gen_result_json(req, &p, &o, &s, secs);
  gen_release(req);
  job_event(job, "progress",
            "{\"stage\":\"done\",\"done\":1000,\"total\":1000,\"eta_s\":0}");
  job_event(job, "result", text ? text : "{\"files\":[]}");
  free(text);
  ih_mapmaker_summary_free(&s);
}
