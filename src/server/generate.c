/* src/server/generate.c: the Generate step (generate.h): the map pipeline on the chosen
 * inputs into a private folder under OUT, then renamed into OUT. */
#define _DEFAULT_SOURCE
#include "isohyp/parallel.h"
#include "server/generate.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "isohyp/crs.h"
#include "isohyp/mapmaker.h"
#include "server/json.h"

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

ih_status generate_area_to_crs(const char *feature, const char *wkt, generate_area **out,
                               ih_error *err) {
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
  size_t total = 0;
  for (const json_node *r = json_first(&d, rings); r; r = json_next(&d, r)) total += r->count;
  generate_area *a = calloc(1, sizeof *a);
  ih_crs *wgs = NULL, *dst = NULL;
  ih_crs_transformer *tr = NULL;
  ih_status st = IH_OK;
  if (!a || !(a->xy = malloc((total ? 2 * total : 1) * sizeof *a->xy)) ||
      !(a->ring_n = calloc(rings->count ? rings->count : 1, sizeof *a->ring_n)))
    st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  if (!st) st = ih_crs_from_user_string("EPSG:4326", &wgs, err);
  if (!st) st = ih_crs_from_user_string(wkt, &dst, err);
  if (!st) st = ih_crs_transformer_new(wgs, dst, &tr, err);
  double *x = NULL, *y = NULL;
  if (!st) {
    a->bbox[0] = a->bbox[1] = INFINITY;
    a->bbox[2] = a->bbox[3] = -INFINITY;
    x = malloc((total ? total : 1) * sizeof *x);
    y = malloc((total ? total : 1) * sizeof *y);
    if (!x || !y) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  size_t at = 0;
  for (const json_node *r = json_first(&d, rings); r && !st; r = json_next(&d, r)) {
    size_t n = r->count, k = 0;
    for (const json_node *p = json_first(&d, r); p && k < n; p = json_next(&d, p), k++) {
      const json_node *u = json_first(&d, p), *v = u ? json_next(&d, u) : NULL;
      x[k] = u ? u->num : NAN;
      y[k] = v ? v->num : NAN;
    }
    st = ih_crs_transformer_apply(tr, x, y, k, err);
    if (st) {
      ih_error_prefix(err, "area: reprojecting to the data's CRS: ");
      break;
    }
    for (size_t v = 0; v < k; v++) {
      if (!isfinite(x[v]) || !isfinite(y[v])) {
        st = ih_fail(err, IH_ERR_CRS, "area: a corner has no place in the data's CRS");
        break;
      }
      double px = as_written(x[v]), py = as_written(y[v]);
      a->xy[2 * (at + v)] = px, a->xy[2 * (at + v) + 1] = py;
      if (px < a->bbox[0]) a->bbox[0] = px;
      if (py < a->bbox[1]) a->bbox[1] = py;
      if (px > a->bbox[2]) a->bbox[2] = px;
      if (py > a->bbox[3]) a->bbox[3] = py;
    }
    at += k;
    a->ring_n[a->rings++] = k;
  }
  free(x);
  free(y);
  ih_crs_transformer_free(tr);
  ih_crs_free(wgs);
  ih_crs_free(dst);
  json_doc_free(&d);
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

/* Remove the private folder and whatever is in it (only plain names: it is ours). */
static void remove_dir(const char *dir) {
  DIR *d = opendir(dir);
  if (d) {
    struct dirent *e;
    char p[4600];
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      snprintf(p, sizeof p, "%.4200s/%.255s", dir, e->d_name);
      unlink(p);
    }
    closedir(d);
  }
  rmdir(dir);
}

static void today(double *year) {
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  ih_error e;
  if (ih_decimal_year(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, year, &e)) *year = 2025.0;
}

const char *const generate_file_ext[GENERATE_FILES] = {"omap", "png", "geojson", "tif",
                                                        "area.geojson"};

int generate_wants(const generate_request *r, generate_file k) {
  switch (k) {
    case GENERATE_OMAP: return 1;
    case GENERATE_PNG: return r->png;
    case GENERATE_GEOJSON: return r->geojson;
    case GENERATE_DEM: return r->dem;
    case GENERATE_AREA: return r->area != NULL;
    default: return 0;
  }
}

/* Where a run writes: its private folder, each file's name there and in OUT. */
typedef struct gen_paths {
  char tmpdir[4200];
  char tmp[GENERATE_FILES][4400], dst[GENERATE_FILES][4400];
} gen_paths;

static void gen_paths_set(const generate_request *req, uint64_t job_id, gen_paths *p) {
  snprintf(p->tmpdir, sizeof p->tmpdir, "%s/.%s.partial-%llu", req->out_dir, req->name,
           (unsigned long long)job_id);
  for (int k = 0; k < GENERATE_FILES; k++) {
    snprintf(p->tmp[k], sizeof p->tmp[k], "%s/%s.%s", p->tmpdir, req->name, generate_file_ext[k]);
    snprintf(p->dst[k], sizeof p->dst[k], "%s/%s.%s", req->out_dir, req->name,
             generate_file_ext[k]);
  }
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
  const char *path = p->tmp[GENERATE_AREA];
  char *text = generate_area_geojson(req->area);
  if (!text) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  FILE *f = fopen(path, "w");
  ih_status st = IH_OK;
  if (!f || fputs(text, f) < 0 || fputc('\n', f) < 0) {
    st = ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
    if (f) fclose(f);
  } else if (fclose(f)) {
    st = ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  }
  free(text);
  return st;
}

/* Into place: only when every file is there, and nothing is overwritten unasked. */
static ih_status gen_move_into_place(const generate_request *req, const gen_paths *p,
                                     ih_error *err) {
  for (int k = 0; k < GENERATE_FILES; k++)
    if (generate_wants(req, k) && !req->overwrite && access(p->dst[k], F_OK) == 0)
      return ih_fail(err, IH_ERR_IO, "%s exists (written meanwhile): nothing was replaced",
                     p->dst[k]);
  for (int k = 0; k < GENERATE_FILES; k++)
    if (generate_wants(req, k) && rename(p->tmp[k], p->dst[k]))
      return ih_fail(err, IH_ERR_IO, "%s: cannot move into place: %s", p->dst[k],
                     strerror(errno));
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
    json_w_kv_int(&w, "bytes", stat(p->dst[k], &sb) ? -1 : (long long)sb.st_size);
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

void generate_run(serve_job *job, void *arg) {
  generate_request *req = arg;
  ih_error err = {0};
  gen_paths p;
  gen_paths_set(req, job->id, &p);
  ih_mapmaker_options o;
  ih_status st = gen_options(req, &p, &o, &err);
  if (st) {
    job_send_error(job, &err);
    return;
  }
  if (mkdir(p.tmpdir, 0755)) {
    ih_fail(&err, IH_ERR_IO, "%s: %s", p.tmpdir, strerror(errno));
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
  if (!st && job_stale(job)) st = ih_fail(&err, IH_ERR_CANCELLED, "cancelled");
  if (!st) st = gen_move_into_place(req, &p, &err);
  remove_dir(p.tmpdir);
  pthread_mutex_destroy(&gp.mu);
  double secs = ih_now_seconds() - gp.t0;
  if (st) {
    if (st != IH_ERR_CANCELLED && !job_stale(job)) job_send_error(job, &err);
    ih_mapmaker_summary_free(&s);
    return;
  }
  char *text = gen_result_json(req, &p, &o, &s, secs);
  job_event(job, "progress",
            "{\"stage\":\"done\",\"done\":1000,\"total\":1000,\"eta_s\":0}");
  job_event(job, "result", text ? text : "{\"files\":[]}");
  free(text);
  ih_mapmaker_summary_free(&s);
}
