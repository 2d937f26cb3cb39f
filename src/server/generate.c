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
  free(r->area);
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

ih_status generate_area_to_crs(const char *feature, const char *wkt, char **out, double bbox[4],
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
  ih_crs *wgs = NULL, *dst = NULL;
  ih_crs_transformer *tr = NULL;
  ih_status st = ih_crs_from_user_string("EPSG:4326", &wgs, err);
  if (!st) st = ih_crs_from_user_string(wkt, &dst, err);
  if (!st) st = ih_crs_transformer_create(wgs, dst, &tr, err);
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_key(&w, "type");
  json_w_string(&w, "FeatureCollection");
  json_w_key(&w, "features");
  json_w_array(&w);
  json_w_object(&w);
  json_w_key(&w, "type");
  json_w_string(&w, "Feature");
  json_w_key(&w, "properties");
  json_w_object(&w);
  json_w_object_end(&w);
  json_w_key(&w, "geometry");
  json_w_object(&w);
  json_w_key(&w, "type");
  json_w_string(&w, "Polygon");
  json_w_key(&w, "coordinates");
  json_w_array(&w);
  bbox[0] = bbox[1] = INFINITY;
  bbox[2] = bbox[3] = -INFINITY;
  double *x = NULL, *y = NULL;
  for (const json_node *r = json_first(&d, rings); r && !st; r = json_next(&d, r)) {
    size_t n = r->count, k = 0;
    double *nx = realloc(x, (n ? n : 1) * sizeof *x), *ny = nx ? realloc(y, (n ? n : 1) * sizeof *y) : NULL;
    if (nx) x = nx;
    if (ny) y = ny;
    if (!nx || !ny) {
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      break;
    }
    for (const json_node *p = json_first(&d, r); p && k < n; p = json_next(&d, p), k++) {
      const json_node *a = json_first(&d, p), *b = a ? json_next(&d, a) : NULL;
      x[k] = a ? a->num : NAN;
      y[k] = b ? b->num : NAN;
    }
    st = ih_crs_transformer_apply(tr, x, y, k, err);
    if (st) {
      ih_error_prefix(err, "area: reprojecting to the data's CRS: ");
      break;
    }
    json_w_array(&w);
    for (size_t v = 0; v < k; v++) {
      if (!isfinite(x[v]) || !isfinite(y[v])) {
        st = ih_fail(err, IH_ERR_CRS, "area: a corner has no place in the data's CRS");
        break;
      }
      json_w_array(&w);
      json_w_fixed(&w, x[v], 4);
      json_w_fixed(&w, y[v], 4);
      json_w_array_end(&w);
      if (x[v] < bbox[0]) bbox[0] = x[v];
      if (y[v] < bbox[1]) bbox[1] = y[v];
      if (x[v] > bbox[2]) bbox[2] = x[v];
      if (y[v] > bbox[3]) bbox[3] = y[v];
    }
    json_w_array_end(&w);
  }
  json_w_array_end(&w);
  json_w_object_end(&w);
  json_w_object_end(&w);
  json_w_array_end(&w);
  json_w_object_end(&w);
  free(x);
  free(y);
  ih_crs_transformer_free(tr);
  ih_crs_free(wgs);
  ih_crs_free(dst);
  json_doc_free(&d);
  if (!st) {
    *out = json_w_take(&w, NULL);
    if (!*out) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  json_w_free(&w);
  return st;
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

void generate_run(serve_job *job, void *arg) {
  generate_request *req = arg;
  ih_error err = {0};
  static const char *const ext[] = {"omap", "png", "geojson", "tif", "area.geojson"};
  const int want[] = {1, req->png, req->geojson, req->dem, req->area != NULL};
  char tmpdir[4200], tmp[5][4400], dst[5][4400];
  snprintf(tmpdir, sizeof tmpdir, "%s/.%s.partial-%llu", req->out_dir, req->name,
           (unsigned long long)job->id);
  for (int k = 0; k < 5; k++) {
    snprintf(tmp[k], sizeof tmp[k], "%s/%s.%s", tmpdir, req->name, ext[k]);
    snprintf(dst[k], sizeof dst[k], "%s/%s.%s", req->out_dir, req->name, ext[k]);
  }
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  ih_status st = ih_params_apply(&req->opt, &o, &err);
  if (st) {
    job_send_error(job, &err);
    return;
  }
  if (mkdir(tmpdir, 0755)) {
    ih_fail(&err, IH_ERR_IO, "%s: %s", tmpdir, strerror(errno));
    job_send_error(job, &err);
    return;
  }
  o.dem.threads = req->threads;
  o.dem.crs = req->crs;
  if (req->area) { /* the area in the data's CRS, kept beside the map (NAME.area.geojson) */
    FILE *f = fopen(tmp[4], "w");
    if (!f || fputs(req->area, f) < 0 || fputc('\n', f) < 0) {
      st = ih_fail(&err, IH_ERR_IO, "%s: %s", tmp[4], strerror(errno));
      if (f) fclose(f);
    } else if (fclose(f)) {
      st = ih_fail(&err, IH_ERR_IO, "%s: %s", tmp[4], strerror(errno));
    } else {
      o.dem.polygon = tmp[4];
    }
  }
  o.wmm = req->wmm;
  o.declination = req->declination;
  today(&o.decimal_year);
  o.out_omap = tmp[0];
  o.out_png = req->png ? tmp[1] : NULL;
  o.out_geojson = req->geojson ? tmp[2] : NULL;
  o.out_dem = req->dem ? tmp[3] : NULL;
  o.png_hillshade = 1;
  o.png_dpi = 150;
  gen_progress gp = {.job = job, .t0 = ih_now_seconds(), .last = 0, .method = o.method.method};
  pthread_mutex_init(&gp.mu, NULL);
  o.progress = (ih_progress){on_progress, &gp};
  job_stage(job, "starting");
  ih_mapmaker_summary s;
  memset(&s, 0, sizeof s);
  if (!st) st = ih_mapmaker_run((const char *const *)req->inputs, req->n, &o, &s, &err);
  if (st && req->area) { /* the polygon is the page's area, not a file the user knows */
    char *p = strstr(err.message, tmp[4]);
    if (p) {
      char fixed[IH_ERROR_MAX];
      snprintf(fixed, sizeof fixed, "%.*sthe area%.200s", (int)(p - err.message), err.message,
               p + strlen(tmp[4]));
      snprintf(err.message, sizeof err.message, "%s", fixed);
    }
  }
  if (!st && job_stale(job)) st = ih_fail(&err, IH_ERR_CANCELLED, "cancelled");
  /* into place: only when every file is there, and nothing is overwritten unasked */
  for (int k = 0; !st && k < 5; k++)
    if (want[k] && !req->overwrite && access(dst[k], F_OK) == 0)
      st = ih_fail(&err, IH_ERR_IO, "%s exists (written meanwhile): nothing was replaced", dst[k]);
  int moved = 0;
  for (int k = 0; !st && k < 5; k++) {
    if (!want[k]) continue;
    if (rename(tmp[k], dst[k]))
      st = ih_fail(&err, IH_ERR_IO, "%s: cannot move into place: %s", dst[k], strerror(errno));
    else
      moved++;
  }
  remove_dir(tmpdir);
  pthread_mutex_destroy(&gp.mu);
  double secs = ih_now_seconds() - gp.t0;
  if (st) {
    if (st != IH_ERR_CANCELLED && !job_stale(job)) job_send_error(job, &err);
    ih_mapmaker_summary_free(&s);
    return;
  }
  (void)moved;
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_key(&w, "files");
  json_w_array(&w);
  for (int k = 0; k < 5; k++) {
    if (!want[k]) continue;
    struct stat sb;
    json_w_object(&w);
    json_w_key(&w, "name");
    json_w_string(&w, strrchr(dst[k], '/') + 1);
    json_w_key(&w, "path");
    json_w_string(&w, dst[k]);
    json_w_key(&w, "bytes");
    json_w_int(&w, stat(dst[k], &sb) ? -1 : (long long)sb.st_size);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_key(&w, "method");
  json_w_string(&w, ih_method_name(o.method.method));
  json_w_key(&w, "epsg");
  json_w_int(&w, s.epsg);
  json_w_key(&w, "scale");
  json_w_int(&w, o.scale);
  static const char *const counts[] = {"contours", "index_contours", "knolls", "elongated_knolls",
                                       "depressions", "slope_lines", "form_lines", "objects"};
  const size_t vals[] = {s.contours, s.index_contours, s.knolls, s.elongated_knolls,
                         s.depressions, s.slope_lines, s.form_lines, s.objects};
  for (int k = 0; k < 8; k++) {
    json_w_key(&w, counts[k]);
    json_w_int(&w, (long long)vals[k]);
  }
  json_w_key(&w, "declination");
  json_w_fixed(&w, s.declination, 3);
  json_w_key(&w, "grivation");
  json_w_fixed(&w, s.grivation, 3);
  json_w_key(&w, "seconds");
  json_w_fixed(&w, secs, 2);
  json_w_key(&w, "warnings");
  json_w_string(&w, s.dem.warnings);
  json_w_key(&w, "command");
  json_w_string(&w, req->command);
  json_w_object_end(&w);
  char *text = json_w_take(&w, NULL);
  json_w_free(&w);
  job_event(job, "progress",
            "{\"stage\":\"done\",\"done\":1000,\"total\":1000,\"eta_s\":0}");
  job_event(job, "result", text ? text : "{\"files\":[]}");
  free(text);
  ih_mapmaker_summary_free(&s);
}
