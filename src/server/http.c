/* src/server/http.c: the HTTP front of `isohyp serve` on libmicrohttpd (server.h): token
 * checks, request bodies with a size limit, routing, the JSON API, the SSE preview stream
 * and the static files built into the binary.
 *
 * libmicrohttpd runs a thread per connection: an SSE stream waits on its job (job_read,
 * a second at a time) without holding up other requests. */
#define _DEFAULT_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include "isohyp/options.h"
#include "server/styles.h"
#include "isohyp/parallel.h"
#include "server/area.h"
#include "server/assets.h"
#include "server/cost.h"
#include "server/generate.h"
#include "server/jobs.h"
#include "server/json.h"
#include "server/outdir.h"
#include "server/preview.h"
#include "server/server.h"
#include "ih_version.h"

struct serve_server {
  serve_config cfg;
  struct MHD_Daemon *daemon;
  serve_jobs jobs;
  serve_area area;
  generate_slot slot;
  preview_cache cache;
  int loopback;   /* bound to a loopback address: the Host header must name it */
  char host_name[INET6_ADDRSTRLEN + 3]; /* --host as a Host header names it ("[::1]") */
  int port;
  int out_fd;     /* a handle on the output folder: every file is written through it */
};

typedef struct req_state {
  char *body;
  size_t len, cap;
  int too_big;
  int answered; /* a response was queued on the first call */
  double t0;    /* when the headers were in (monotonic seconds) */
} req_state;

/* ---- responses ---- */

static void common_headers(struct MHD_Response *r) {
  MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
  MHD_add_response_header(r, "Referrer-Policy", "no-referrer");
  MHD_add_response_header(r, "X-Frame-Options", "DENY");
}

static enum MHD_Result send_text(struct MHD_Connection *c, unsigned status, const char *mime,
                                 char *text, size_t len) {
  if (!text) {
    static char oom[] = "{\"error\":\"out of memory\"}";
    text = oom, len = sizeof oom - 1, status = MHD_HTTP_INTERNAL_SERVER_ERROR;
    struct MHD_Response *r = MHD_create_response_from_buffer(len, text, MHD_RESPMEM_PERSISTENT);
    if (!r) return MHD_NO;
    enum MHD_Result q = MHD_queue_response(c, status, r);
    MHD_destroy_response(r);
    return q;
  }
  struct MHD_Response *r = MHD_create_response_from_buffer(len, text, MHD_RESPMEM_MUST_FREE);
  if (!r) {
    free(text);
    return MHD_NO;
  }
  common_headers(r);
  MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, mime);
  MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
  if (status == MHD_HTTP_UNAUTHORIZED) MHD_add_response_header(r, "WWW-Authenticate", "Bearer");
  enum MHD_Result q = MHD_queue_response(c, status, r);
  MHD_destroy_response(r);
  return q;
}

static enum MHD_Result send_json(struct MHD_Connection *c, unsigned status, char *json) {
  return send_text(c, status, "application/json; charset=utf-8", json, json ? strlen(json) : 0);
}

static enum MHD_Result send_error(struct MHD_Connection *c, unsigned status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static enum MHD_Result send_error(struct MHD_Connection *c, unsigned status, const char *fmt, ...) {
  char msg[IH_ERROR_MAX + 200];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "error", msg);
  json_w_kv_int(&w, "status", status);
  json_w_object_end(&w);
  return send_json(c, status, json_w_take(&w, NULL));
}

static unsigned status_of(ih_status s) {
  switch (s) {
    case IH_ERR_ARG:
    case IH_ERR_CRS:
    case IH_ERR_FORMAT: return MHD_HTTP_BAD_REQUEST;
    case IH_ERR_UNSUPPORTED: return MHD_HTTP_NOT_IMPLEMENTED;
    case IH_ERR_NOMEM: return MHD_HTTP_SERVICE_UNAVAILABLE;
    default: return MHD_HTTP_INTERNAL_SERVER_ERROR;
  }
}

/* ---- access ---- */

/* given[0..len) is the token: every byte of it, a NUL included (?token=T%00zz is not T),
 * compared in constant time (only the length, which is public, can end it early). */
static int token_equal(const char *given, size_t len, const char *token) {
  size_t n = strlen(token);
  if (!given || len != n) return 0;
  unsigned char diff = 0;
  for (size_t i = 0; i < n; i++) diff |= (unsigned char)(given[i] ^ token[i]);
  return diff == 0;
}

static int authorized(const serve_server *s, struct MHD_Connection *c) {
  const char *v = NULL;
  size_t len = 0;
  if (MHD_lookup_connection_value_n(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_AUTHORIZATION,
                                    strlen(MHD_HTTP_HEADER_AUTHORIZATION), &v, &len) == MHD_YES &&
      v && len >= 7 && !strncmp(v, "Bearer ", 7) && token_equal(v + 7, len - 7, s->cfg.token))
    return 1;
  v = NULL;
  len = 0;
  if (MHD_lookup_connection_value_n(c, MHD_GET_ARGUMENT_KIND, "token", 5, &v, &len) != MHD_YES)
    return 0;
  return token_equal(v, len, s->cfg.token);
}

/* Is h the host name `name`, with at most a port after it (":" and 1 to 5 digits)? Names
 * are compared without regard to case (RFC 9110 §4.2.3). */
static int host_is(const char *h, const char *name) {
  size_t n = strlen(name);
  if (strncasecmp(h, name, n)) return 0;
  const char *port = h + n;
  if (!*port) return 1;
  if (*port++ != ':') return 0;
  size_t digits = strspn(port, "0123456789");
  return digits >= 1 && digits <= 5 && !port[digits];
}

/* On a loopback address, the Host header must name this server: localhost, 127.0.0.1,
 * [::1] or the address given with --host, each with an optional port. Anything else (a
 * page elsewhere whose name was made to point here, DNS rebinding, and names that only
 * start like these, "127.0.0.1.evil.example") is turned away. */
static int host_ok(const serve_server *s, struct MHD_Connection *c) {
  if (!s->loopback) return 1;
  const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
  if (!h) return 1; /* HTTP/1.0 */
  static const char *const names[] = {"localhost", "127.0.0.1", "[::1]"};
  for (size_t k = 0; k < sizeof names / sizeof *names; k++)
    if (host_is(h, names[k])) return 1;
  return s->host_name[0] && host_is(h, s->host_name);
}

/* ---- JSON helpers ---- */

static int parse_body(req_state *rs, json_doc *d, char *msg, size_t size) {
  if (!rs->len) {
    snprintf(msg, size, "the request needs a JSON body");
    return -1;
  }
  json_limits lim = {.max_bytes = SERVE_MAX_BODY, .max_depth = 32, .max_values = 200000};
  char e[200];
  if (json_parse(rs->body, rs->len, &lim, d, e, sizeof e)) {
    snprintf(msg, size, "malformed JSON: %s", e);
    return -1;
  }
  return 0;
}

/* Only the keys listed (NULL-terminated) may appear in obj. */
static int only_keys(const json_doc *d, const json_node *obj, const char *const *keys, char *msg,
                     size_t size) {
  if (!obj || obj->type != JSON_OBJECT) {
    snprintf(msg, size, "a JSON object is expected");
    return -1;
  }
  for (const json_node *m = json_first(d, obj); m; m = json_next(d, m)) {
    size_t k = 0;
    while (keys[k] && strcmp(keys[k], m->key)) k++;
    if (!keys[k]) {
      snprintf(msg, size, "unknown key \"%.60s\"", m->key);
      return -1;
    }
  }
  return 0;
}

/* A non-negative integer below limit. */
static int get_index(const json_node *n, double limit, size_t *out) {
  if (!n || n->type != JSON_NUMBER || n->num < 0 || n->num >= limit || n->num != (double)(long long)n->num)
    return -1;
  *out = (size_t)n->num;
  return 0;
}

/* {"interval": 2.5, "method": "raw", "form-lines": false, "scale": "10000", ...} */
static int parse_options(const serve_server *s, const json_doc *d, const json_node *obj, ih_params *o,
                         char *msg, size_t size) {
  ih_params_default(o);
  o->vector = s->cfg.vector; /* the vector files the server was started with (--vector) */
  if (!obj) return 0;
  if (obj->type != JSON_OBJECT) {
    snprintf(msg, size, "\"options\" must be an object");
    return -1;
  }
  ih_error err = {0};
  for (const json_node *m = json_first(d, obj); m; m = json_next(d, m)) {
    const ih_param_desc *od = ih_param_find(m->key);
    if (!od) {
      snprintf(msg, size, "unknown option \"%.60s\"", m->key);
      return -1;
    }
    ih_status st;
    char same[IH_ERROR_MAX];
    if (od->type == IH_PARAM_FILES) /* what the server reports, echoed back, changes nothing */
      ih_param_format(o, od, same, sizeof same);
    if (od->type == IH_PARAM_FILES && !(m->type == JSON_STRING && !strcmp(m->str, same)))
      /* the server reads only the files it was started with */
      st = ih_fail(&err, IH_ERR_ARG, "option %s: the server takes no file names; start it with "
                   "isohyp serve --%s FILE", od->name, od->name);
    else if (od->type == IH_PARAM_FILES)
      st = IH_OK;
    else if (m->type == JSON_NUMBER)
      st = ih_param_set_number(o, od->name, m->num, &err);
    else if (m->type == JSON_TRUE || m->type == JSON_FALSE)
      st = od->type == IH_PARAM_BOOL ? ih_param_set_number(o, od->name, m->type == JSON_TRUE, &err)
                                       : ih_fail(&err, IH_ERR_ARG, "option %s is not on/off", od->name);
    else if (m->type == JSON_STRING && strlen(m->str) == m->len)
      st = ih_param_set_text(o, od->name, m->str, &err);
    else
      st = ih_fail(&err, IH_ERR_ARG, "option %s wants a number, a string or true/false", od->name);
    if (st) {
      snprintf(msg, size, "%s", err.message);
      return -1;
    }
  }
  if (ih_params_check(o, &err)) {
    snprintf(msg, size, "%s", err.message);
    return -1;
  }
  return 0;
}

/* The `isohyp map` line for o on the inputs ids[0..n) (all inputs when ids is NULL),
 * writing OUT/NAME.omap. */
static char *command_line_for(serve_server *s, const ih_params *o, const size_t *ids, size_t n,
                              const char *name) {
  serve_catalog *cat = s->cfg.catalog;
  if (!ids) n = cat->n;
  const char **in = calloc(n ? n : 1, sizeof *in);
  if (!in) return NULL;
  for (size_t i = 0; i < n; i++) in[i] = cat->in[ids ? ids[i] : i].path;
  char outp[4200];
  snprintf(outp, sizeof outp, "%s/%s.omap", s->cfg.out_dir, name);
  size_t need = ih_params_command(o, in, n, outp, 0, NULL, 0);
  char *buf = malloc(need + 1);
  if (buf) ih_params_command(o, in, n, outp, 0, buf, need + 1);
  free(in);
  return buf;
}

/* path as one word for a POSIX shell (single quotes where needed); malloc'd. */
static char *shell_word(const char *p) {
  int safe = *p != '\0' && *p != '-';
  for (const char *c = p; *c; c++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./:,+=@%", *c))
      safe = 0;
  char *out = malloc(4 * strlen(p) + 3), *o = out;
  if (!out) return NULL;
  if (safe) return strcpy(out, p);
  *o++ = '\'';
  for (const char *c = p; *c; c++) {
    if (*c == '\'') {
      memcpy(o, "'\\''", 4);
      o += 4;
    } else {
      *o++ = *c;
    }
  }
  *o++ = '\'';
  *o = '\0';
  return out;
}

static char *command_line(serve_server *s, const ih_params *o) {
  return command_line_for(s, o, NULL, 0, "map");
}

/* ---- routes ---- */

static enum MHD_Result get_options(struct MHD_Connection *c) {
  json_w w;
  json_w_init(&w);
  static const char *const types[] = {"number", "integer", "boolean", "choice", "number", "files", "names"};
  json_w_object(&w);
  json_w_key(&w, "options");
  json_w_array(&w);
  for (size_t i = 0; i < ih_param_count(); i++) {
    const ih_param_desc *d = ih_param_at(i);
    char def[64];
    json_w_object(&w);
    json_w_kv_str(&w, "name", d->name);
    json_w_kv_str(&w, "type", types[d->type]);
    json_w_kv_str(&w, "label", d->label);
    json_w_kv_str(&w, "help", d->help);
    json_w_kv_str(&w, "unit", d->unit);
    json_w_kv_str(&w, "group", ih_param_group(d));
    json_w_key(&w, "default");
    if (d->type == IH_PARAM_BOOL)
      json_w_bool(&w, d->def != 0);
    else if (d->type == IH_PARAM_CHOICE || d->type == IH_PARAM_FILES || d->type == IH_PARAM_NAMES || (d->zero_name && d->def == 0)) {
      ih_param_format_default(d, def, sizeof def);
      json_w_string(&w, def);
    } else
      json_w_number(&w, d->def);
    if (d->type == IH_PARAM_NUMBER || d->type == IH_PARAM_INT || d->type == IH_PARAM_LIMIT) {
      json_w_kv_num(&w, "min", d->min);
      json_w_kv_num(&w, "max", d->max);
      /* the word that may stand for 0, "chosen from the data" (res: "auto") */
      if (d->zero_name) json_w_kv_str(&w, "auto", d->zero_name);
    }
    if (d->type == IH_PARAM_LIMIT) json_w_kv_str(&w, "none", "none"); /* the word for no limit */
    if (d->type == IH_PARAM_CHOICE || d->type == IH_PARAM_NAMES) {
      json_w_key(&w, "choices");
      json_w_array(&w);
      for (size_t k = 0; d->choices[k]; k++) json_w_string(&w, d->choices[k]);
      json_w_array_end(&w);
    }
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_object_end(&w);
  return send_json(c, MHD_HTTP_OK, json_w_take(&w, NULL));
}

static enum MHD_Result post_command(serve_server *s, struct MHD_Connection *c, req_state *rs) {
  json_doc d;
  char msg[IH_ERROR_MAX + 64];
  if (parse_body(rs, &d, msg, sizeof msg)) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  static const char *const keys[] = {"options", NULL};
  ih_params o;
  int bad = only_keys(&d, json_root(&d), keys, msg, sizeof msg) ||
            parse_options(s, &d, json_get(&d, json_root(&d), "options"), &o, msg, sizeof msg);
  json_doc_free(&d);
  if (bad) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  char *cmd = command_line(s, &o);
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "command", cmd);
  json_w_key(&w, "options");
  json_w_object(&w);
  for (size_t i = 0; i < ih_param_count(); i++) {
    char v[64];
    ih_param_format(&o, ih_param_at(i), v, sizeof v);
    json_w_key(&w, ih_param_at(i)->name);
    json_w_string(&w, v);
  }
  json_w_object_end(&w);
  json_w_object_end(&w);
  free(cmd);
  return send_json(c, MHD_HTTP_OK, json_w_take(&w, NULL));
}

static ssize_t sse_reader(void *cls, uint64_t pos, char *buf, size_t max) {
  (void)pos;
  long n = job_read(cls, buf, max);
  return n < 0 ? MHD_CONTENT_READER_END_OF_STREAM : (ssize_t)n;
}

static void sse_free(void *cls) {
  job_client_gone(cls);
  job_release(cls);
}

static enum MHD_Result sse_response(struct MHD_Connection *c, serve_job *job);

static enum MHD_Result post_preview(serve_server *s, struct MHD_Connection *c, req_state *rs) {
  json_doc d;
  char msg[IH_ERROR_MAX + 64];
  if (parse_body(rs, &d, msg, sizeof msg)) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  static const char *const keys[] = {"file", "tile", "options", "compare", "layers", NULL};
  const json_node *root = json_root(&d);
  preview_request *req = calloc(1, sizeof *req);
  size_t file = 0, ti = 0, tj = 0;
  unsigned status = MHD_HTTP_BAD_REQUEST;
  ih_error err = {0};
  int bad = !req;
  if (!req) snprintf(msg, sizeof msg, "out of memory");
  if (!bad) bad = only_keys(&d, root, keys, msg, sizeof msg);
  if (!bad && get_index(json_get(&d, root, "file"), 1e9, &file)) {
    snprintf(msg, sizeof msg, "\"file\" must be the id of an input (a number from /api/files): "
                              "files are named by id, never by path");
    bad = 1;
  }
  if (!bad && file >= s->cfg.catalog->n) {
    snprintf(msg, sizeof msg, "no file with id %zu", file);
    status = MHD_HTTP_NOT_FOUND;
    bad = 1;
  }
  if (!bad) {
    const json_node *t = json_get(&d, root, "tile");
    if (t && (t->type != JSON_ARRAY || t->count != 2 || get_index(json_first(&d, t), 1e6, &ti) ||
              get_index(json_next(&d, json_first(&d, t)), 1e6, &tj))) {
      snprintf(msg, sizeof msg, "\"tile\" must be [i, j], the tile's column and row");
      bad = 1;
    }
  }
  if (!bad) bad = parse_options(s, &d, json_get(&d, root, "options"), &req->opt, msg, sizeof msg);
  if (!bad) { /* "layers": true, the base map's layers too (preview_layers.h) */
    const json_node *l = json_get(&d, root, "layers");
    if (l && l->type != JSON_TRUE && l->type != JSON_FALSE && l->type != JSON_NULL) {
      snprintf(msg, sizeof msg, "\"layers\" must be true or false");
      bad = 1;
    }
    req->layers = l && l->type == JSON_TRUE;
  }
  if (!bad) {
    const json_node *cmp = json_get(&d, root, "compare");
    if (cmp && cmp->type != JSON_NULL) {
      req->compare = 1;
      if (parse_options(s, &d, cmp, &req->cmp, msg, sizeof msg)) {
        char m2[sizeof msg];
        snprintf(m2, sizeof m2, "compare: %.1000s", msg);
        snprintf(msg, sizeof msg, "%s", m2);
        bad = 1;
      }
    }
  }
  json_doc_free(&d);
  if (!bad && catalog_snapshot(s->cfg.catalog, file, &req->input, &err)) {
    snprintf(msg, sizeof msg, "%s", err.message);
    status = status_of(err.code);
    bad = 1;
  }
  if (!bad && ((int)ti >= req->input.tiles_x || (int)tj >= req->input.tiles_y)) {
    snprintf(msg, sizeof msg, "tile %zu,%zu is outside the %dx%d tiles of %s", ti, tj,
             req->input.tiles_x, req->input.tiles_y, req->input.name);
    bad = 1;
  }
  if (!bad && cost_check_preview(&req->input, &req->opt, req->compare ? &req->cmp : NULL, &err)) {
    snprintf(msg, sizeof msg, "%s", err.message);
    status = MHD_HTTP_CONTENT_TOO_LARGE;
    bad = 1;
  }
  if (bad) {
    preview_request_free(req);
    return send_error(c, status, "%s", msg);
  }
  req->file = file;
  req->cache = &s->cache;
  req->ti = (int)ti, req->tj = (int)tj;
  req->threads = s->cfg.threads;
  req->command = command_line(s, &req->opt);
  req->wmm = s->cfg.wmm;
  req->declination = s->cfg.declination;
  serve_job *job = jobs_submit(&s->jobs, JOB_PREVIEW, preview_run, req, preview_request_free);
  return sse_response(c, job);
}

/* The SSE stream of a job just submitted (NULL: out of memory). */
static enum MHD_Result sse_response(struct MHD_Connection *c, serve_job *job) {
  if (!job) return send_error(c, MHD_HTTP_SERVICE_UNAVAILABLE, "out of memory");
  struct MHD_Response *r =
      MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 64 * 1024, sse_reader, job, sse_free);
  if (!r) {
    sse_free(job);
    return MHD_NO;
  }
  common_headers(r);
  MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, "text/event-stream; charset=utf-8");
  MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
  MHD_add_response_header(r, "X-Accel-Buffering", "no");
  char id[32];
  snprintf(id, sizeof id, "%llu", (unsigned long long)job->id);
  MHD_add_response_header(r, "X-Isohyp-Job", id);
  enum MHD_Result q = MHD_queue_response(c, MHD_HTTP_OK, r);
  MHD_destroy_response(r);
  return q;
}

static enum MHD_Result put_area(serve_server *s, struct MHD_Connection *c, req_state *rs) {
  json_doc d;
  char msg[IH_ERROR_MAX + 64];
  if (parse_body(rs, &d, msg, sizeof msg)) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  char *norm = NULL;
  int bad = area_normalize(&d, json_root(&d), &norm, msg, sizeof msg);
  json_doc_free(&d);
  if (bad) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  ih_error err = {0};
  if (area_set(&s->area, norm, &err))
    return send_error(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "%s", err.message);
  return send_json(c, MHD_HTTP_OK, area_get(&s->area));
}

static enum MHD_Result post_crs(serve_server *s, struct MHD_Connection *c, req_state *rs, size_t id) {
  json_doc d;
  char msg[IH_ERROR_MAX + 64];
  if (parse_body(rs, &d, msg, sizeof msg)) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  static const char *const keys[] = {"epsg", NULL};
  size_t epsg = 0;
  int bad = only_keys(&d, json_root(&d), keys, msg, sizeof msg);
  if (!bad && (get_index(json_get(&d, json_root(&d), "epsg"), 1e6, &epsg) || epsg == 0)) {
    snprintf(msg, sizeof msg, "\"epsg\" must be an EPSG code (a positive integer)");
    bad = 1;
  }
  json_doc_free(&d);
  if (bad) return send_error(c, MHD_HTTP_BAD_REQUEST, "%s", msg);
  ih_error err = {0};
  if (catalog_set_crs(s->cfg.catalog, id, (int)epsg, &err))
    return send_error(c, status_of(err.code), "%s", err.message);
  return send_json(c, MHD_HTTP_OK, catalog_file_json(s->cfg.catalog, id));
}

/* ---- generate ---- */

static int get_bool(const json_node *n, int *out) {
  if (!n) return 0;
  if (n->type != JSON_TRUE && n->type != JSON_FALSE) return -1;
  *out = n->type == JSON_TRUE;
  return 0;
}

/* A Generate request being checked, step by step: each step returns ih_status with the
 * reason in an ih_error and, when the answer is not 400, the HTTP status in `status`. */
typedef struct gen_draft {
  generate_request *req;
  char name[GENERATE_NAME_MAX + 1];
  size_t *ids, nids;
  char *area;             /* the page's area (EPSG:4326 Feature), NULL: none */
  serve_snapshot first;   /* the first input */
  double ext[4];          /* the inputs' bounds: xmin, ymin, xmax, ymax */
  double z[2];            /* their heights: min, max */
  unsigned status;
} gen_draft;

static ih_status gen_fail(gen_draft *g, unsigned status, ih_error *err, const char *msg) {
  char copy[IH_ERROR_MAX]; /* msg may be err->message */
  size_t n = strnlen(msg, sizeof copy - 1);
  memcpy(copy, msg, n);
  copy[n] = '\0';
  g->status = status;
  return ih_fail(err, IH_ERR_ARG, "%s", copy);
}

/* "name": NAME of NAME.omap. */
static ih_status gen_parse_name(const json_doc *d, const json_node *root, gen_draft *g,
                                ih_error *err) {
  char msg[IH_ERROR_MAX];
  const json_node *n = json_get(d, root, "name");
  if (!n || n->type != JSON_STRING || strlen(n->str) != n->len)
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err,
                    "\"name\" must be the map's name (it becomes NAME.omap)");
  if (generate_name_ok(n->str, g->name, msg, sizeof msg))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  return IH_OK;
}

/* "files": the ids of the inputs, each once. */
static ih_status gen_parse_files(const serve_server *s, const json_doc *d, const json_node *root,
                                 gen_draft *g, ih_error *err) {
  const serve_catalog *cat = s->cfg.catalog;
  const json_node *f = json_get(d, root, "files");
  if (!f || f->type != JSON_ARRAY || f->count < 1 || f->count > cat->n)
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err,
                    "\"files\" must list the ids of the inputs to map (from /api/files)");
  if (!(g->ids = calloc(f->count, sizeof *g->ids)))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, "out of memory");
  for (const json_node *e = json_first(d, f); e; e = json_next(d, e)) {
    size_t id;
    char msg[96];
    if (get_index(e, 1e9, &id))
      return gen_fail(g, MHD_HTTP_BAD_REQUEST, err,
                      "\"files\" holds ids (numbers from /api/files), never paths");
    if (id >= cat->n) {
      snprintf(msg, sizeof msg, "no file with id %zu", id);
      return gen_fail(g, MHD_HTTP_NOT_FOUND, err, msg);
    }
    for (size_t k = 0; k < g->nids; k++)
      if (g->ids[k] == id) {
        snprintf(msg, sizeof msg, "file %zu is listed twice", id);
        return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
      }
    g->ids[g->nids++] = id;
  }
  return IH_OK;
}

/* "outputs", "overwrite", "options" and "area" (absent: the server's area). */
static ih_status gen_parse_rest(serve_server *s, const json_doc *d, const json_node *root,
                                gen_draft *g, ih_error *err) {
  static const char *const out_keys[] = {"png", "geojson", "dem", NULL};
  char msg[IH_ERROR_MAX];
  generate_request *req = g->req;
  const json_node *o = json_get(d, root, "outputs");
  if (o && only_keys(d, o, out_keys, msg, sizeof msg))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  if (o && (get_bool(json_get(d, o, "png"), &req->png) ||
            get_bool(json_get(d, o, "geojson"), &req->geojson) ||
            get_bool(json_get(d, o, "dem"), &req->dem)))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err,
                    "\"outputs\" is {\"png\": bool, \"geojson\": bool, \"dem\": bool}");
  if (get_bool(json_get(d, root, "overwrite"), &req->overwrite))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, "\"overwrite\" is true or false");
  if (parse_options(s, d, json_get(d, root, "options"), &req->opt, msg, sizeof msg))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  const json_node *a = json_get(d, root, "area");
  if (a) {
    if (area_normalize(d, a, &g->area, msg, sizeof msg))
      return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  } else if (!(g->area = area_get(&s->area))) {
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, "out of memory");
  } else if (!strcmp(g->area, "null")) {
    free(g->area);
    g->area = NULL;
  }
  return IH_OK;
}

/* Parse the body: the keys known, then each. */
static ih_status gen_parse(serve_server *s, req_state *rs, gen_draft *g, ih_error *err) {
  static const char *const keys[] = {"name", "files", "options", "area", "outputs", "overwrite",
                                     NULL};
  json_doc d;
  char msg[IH_ERROR_MAX];
  if (parse_body(rs, &d, msg, sizeof msg)) return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  const json_node *root = json_root(&d);
  ih_status st = only_keys(&d, root, keys, msg, sizeof msg)
                     ? gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg) : IH_OK;
  if (!st) st = gen_parse_name(&d, root, g, err);
  if (!st) st = gen_parse_files(s, &d, root, g, err);
  if (!st) st = gen_parse_rest(s, &d, root, g, err);
  json_doc_free(&d);
  return st;
}

/* The inputs: readable facts, one CRS; their paths into the request, their bounds into
 * g->ext. */
static ih_status gen_resolve_inputs(serve_server *s, gen_draft *g, ih_error *err) {
  generate_request *req = g->req;
  char msg[IH_ERROR_MAX];
  g->ext[0] = g->ext[1] = INFINITY;
  g->ext[2] = g->ext[3] = -INFINITY;
  g->z[0] = INFINITY, g->z[1] = -INFINITY;
  if (!(req->inputs = calloc(g->nids, sizeof *req->inputs)))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, "out of memory");
  ih_crs *crs0 = NULL;
  ih_status st = IH_OK;
  for (size_t k = 0; !st && k < g->nids; k++) {
    serve_snapshot sn;
    if (catalog_snapshot(s->cfg.catalog, g->ids[k], &sn, err)) {
      st = gen_fail(g, status_of(err->code), err, err->message);
      break;
    }
    if (!sn.crs_wkt) {
      snprintf(msg, sizeof msg, "%s has no usable CRS: set its EPSG code first (Files step)",
               sn.name);
      st = gen_fail(g, MHD_HTTP_CONFLICT, err, msg);
    } else if (k == 0) {
      if (ih_crs_from_user_string(sn.crs_wkt, &crs0, err))
        st = gen_fail(g, MHD_HTTP_BAD_REQUEST, err, err->message);
    } else {
      ih_crs *ck = NULL;
      if (ih_crs_from_user_string(sn.crs_wkt, &ck, err) || !ih_crs_equivalent(crs0, ck)) {
        snprintf(msg, sizeof msg,
                 "%s and %s are in different CRSs (%s, %s): one map is made from files in "
                 "one CRS; generate them separately",
                 g->first.name, sn.name, ih_crs_name(crs0), ck ? ih_crs_name(ck) : "?");
        st = gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
      }
      ih_crs_free(ck);
    }
    if (!st) {
      if (!(req->inputs[req->n++] = strdup(sn.path)))
        st = gen_fail(g, MHD_HTTP_BAD_REQUEST, err, "out of memory");
      if (sn.min[0] < g->ext[0]) g->ext[0] = sn.min[0];
      if (sn.min[1] < g->ext[1]) g->ext[1] = sn.min[1];
      if (sn.max[0] > g->ext[2]) g->ext[2] = sn.max[0];
      if (sn.max[1] > g->ext[3]) g->ext[3] = sn.max[1];
      if (sn.min[2] < g->z[0]) g->z[0] = sn.min[2];
      if (sn.max[2] > g->z[1]) g->z[1] = sn.max[2];
      if (sn.crs_from_user && !req->crs) req->crs = strdup(sn.crs_wkt);
    }
    if (k == 0 && !st) g->first = sn;
    else catalog_snapshot_free(&sn);
  }
  ih_crs_free(crs0);
  return st;
}

/* The area in the inputs' CRS, over the data. */
static ih_status gen_resolve_area(gen_draft *g, ih_error *err) {
  if (!g->area) return IH_OK;
  generate_request *req = g->req;
  if (generate_area_to_crs(g->area, g->first.crs_wkt, g->ext, &req->area, err))
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, err->message);
  const double *bb = req->area->bbox, *ext = g->ext;
  if (!req->area->rings || bb[2] < ext[0] || bb[0] > ext[2] || bb[3] < ext[1] || bb[1] > ext[3]) {
    char msg[IH_ERROR_MAX];
    snprintf(msg, sizeof msg,
             "the area polygon lies outside the files chosen (%s%s): draw it over the data, "
             "or clear it to map the whole files",
             g->first.name, g->nids > 1 ? " and the others" : "");
    return gen_fail(g, MHD_HTTP_BAD_REQUEST, err, msg);
  }
  return IH_OK;
}

/* What the map will cost (cost.h): the part of the inputs inside the area, at the
 * resolution of the map; refused (413) beyond the levels or the memory allowed. */
static ih_status gen_check_cost(gen_draft *g, ih_error *err) {
  double ext[4] = {g->ext[0], g->ext[1], g->ext[2], g->ext[3]};
  if (g->req->area && g->req->area->rings) {
    const double *bb = g->req->area->bbox;
    ext[0] = fmax(ext[0], bb[0]), ext[1] = fmax(ext[1], bb[1]);
    ext[2] = fmin(ext[2], bb[2]), ext[3] = fmin(ext[3], bb[3]);
  }
  if (cost_check_map(ext, g->z[0], g->z[1], g->first.kind == SERVE_LIDAR, g->first.gt[1],
                     &g->req->opt, err))
    return gen_fail(g, MHD_HTTP_CONTENT_TOO_LARGE, err, err->message);
  return IH_OK;
}

/* A declination to rotate the map by, and no file of the map's in OUT unless overwriting. */
static ih_status gen_check_outputs(serve_server *s, gen_draft *g, ih_error *err) {
  if (!s->cfg.wmm && !s->cfg.have_declination)
    return gen_fail(g, MHD_HTTP_SERVICE_UNAVAILABLE, err, s->cfg.magnetic_note);
  for (int k = 0; !g->req->overwrite && k < GENERATE_FILES; k++) {
    char name[GENERATE_NAME_MAX + 16], p[4400], msg[IH_ERROR_MAX + 200];
    snprintf(name, sizeof name, "%s.%s", g->name, generate_file_ext[k]);
    snprintf(p, sizeof p, "%s/%s", s->cfg.out_dir, name);
    struct stat sb; /* a link counts as there, dangling or not */
    if (generate_wants(g->req, k) && fstatat(s->out_fd, name, &sb, AT_SYMLINK_NOFOLLOW) == 0) {
      snprintf(msg, sizeof msg, "%.1000s exists: choose another name, or allow overwriting", p);
      return gen_fail(g, MHD_HTTP_CONFLICT, err, msg);
    }
  }
  return IH_OK;
}

/* The `isohyp map` line of the request, with --polygon OUT/NAME.area.geojson when it has
 * an area (the file written beside the map); malloc'd, NULL when out of memory. */
static char *gen_command(serve_server *s, const gen_draft *g) {
  char *cmd = command_line_for(s, &g->req->opt, g->ids, g->nids, g->name);
  if (!cmd || !g->req->area) return cmd;
  char poly[4400];
  snprintf(poly, sizeof poly, "%s/%s.%s", s->cfg.out_dir, g->name,
           generate_file_ext[GENERATE_AREA]);
  char *q = shell_word(poly);
  size_t n = strlen(cmd) + (q ? strlen(q) : 0) + 16;
  char *full = q ? malloc(n) : NULL;
  if (full) snprintf(full, n, "%s --polygon %s", cmd, q);
  free(q);
  free(cmd);
  return full;
}

/* Hold the slot (one map at a time) and fill in the rest of the request. */
static ih_status gen_finish_request(serve_server *s, gen_draft *g, ih_error *err) {
  generate_request *req = g->req;
  if (!(req->ticket = generate_slot_take(&s->slot)))
    return gen_fail(g, MHD_HTTP_CONFLICT, err, "a map is being generated: wait for it, or cancel it");
  req->slot = &s->slot;
  req->out_dir = strdup(s->cfg.out_dir);
  req->out_fd = s->out_fd;
  req->name = strdup(g->name);
  req->threads = s->cfg.threads;
  req->wmm = s->cfg.wmm;
  req->declination = s->cfg.declination;
  req->command = gen_command(s, g);
  if (!req->out_dir || !req->name)
    return gen_fail(g, MHD_HTTP_SERVICE_UNAVAILABLE, err, "out of memory");
  return IH_OK;
}

static enum MHD_Result post_generate(serve_server *s, struct MHD_Connection *c, req_state *rs) {
  gen_draft g = {.req = calloc(1, sizeof *g.req), .status = MHD_HTTP_BAD_REQUEST};
  ih_error err = {0};
  ih_status st = g.req ? IH_OK : gen_fail(&g, MHD_HTTP_BAD_REQUEST, &err, "out of memory");
  if (!st) st = gen_parse(s, rs, &g, &err);
  if (!st) st = gen_resolve_inputs(s, &g, &err);
  if (!st) st = gen_resolve_area(&g, &err);
  if (!st) st = gen_check_cost(&g, &err);
  if (!st) st = gen_check_outputs(s, &g, &err);
  if (!st) st = gen_finish_request(s, &g, &err);
  catalog_snapshot_free(&g.first);
  free(g.ids);
  free(g.area);
  if (st) {
    generate_request_free(g.req);
    return send_error(c, g.status, "%s", err.message);
  }
  return sse_response(c, jobs_submit(&s->jobs, JOB_GENERATE, generate_run, g.req,
                                     generate_request_free));
}

static enum MHD_Result post_generate_cancel(serve_server *s, struct MHD_Connection *c) {
  pthread_mutex_lock(&s->slot.mu);
  int busy = s->slot.busy != 0;
  pthread_mutex_unlock(&s->slot.mu);
  if (busy) jobs_cancel(&s->jobs, JOB_GENERATE);
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_bool(&w, "cancelled", busy);
  json_w_object_end(&w);
  return send_json(c, MHD_HTTP_OK, json_w_take(&w, NULL));
}

static enum MHD_Result get_status(serve_server *s, struct MHD_Connection *c) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "version", IH_VERSION);
  json_w_kv_int(&w, "inputs", (long long)s->cfg.catalog->n);
  json_w_kv_str(&w, "out", s->cfg.out_dir);
  int can = s->cfg.wmm || s->cfg.have_declination;
  json_w_kv_bool(&w, "generate", can);
  json_w_kv_str(&w, "generate_note", can ? "" : s->cfg.magnetic_note);
  json_w_key(&w, "magnetic");
  if (s->cfg.wmm) json_w_string(&w, "World Magnetic Model");
  else if (s->cfg.have_declination) json_w_string(&w, "declination given");
  else json_w_null(&w);
  pthread_mutex_lock(&s->slot.mu);
  int busy = s->slot.busy != 0;
  pthread_mutex_unlock(&s->slot.mu);
  json_w_kv_bool(&w, "generating", busy);
  json_w_object_end(&w);
  return send_json(c, MHD_HTTP_OK, json_w_take(&w, NULL));
}

static int is_get(const char *m) { return !strcmp(m, "GET") || !strcmp(m, "HEAD"); }

static enum MHD_Result wrong_method(struct MHD_Connection *c, const char *method, const char *url) {
  return send_error(c, MHD_HTTP_METHOD_NOT_ALLOWED, "%s is not allowed on %s", method, url);
}

/* /api/files/{id}[/rest]: *id, and rest ("" or "/tiles", "/crs"). -1: not a number. */
static int parse_file_url(const char *p, size_t *id, const char **rest) {
  size_t n = 0, v = 0;
  while (p[n] >= '0' && p[n] <= '9' && n < 10) v = v * 10 + (size_t)(p[n] - '0'), n++;
  if (n == 0 || n == 10 || (p[n] && p[n] != '/')) return -1;
  *id = v;
  *rest = p + n;
  return 0;
}

static enum MHD_Result api(serve_server *s, struct MHD_Connection *c, const char *url,
                           const char *method, req_state *rs) {
  serve_catalog *cat = s->cfg.catalog;
  if (!strcmp(url, "/api/files")) {
    if (!is_get(method)) return wrong_method(c, method, url);
    return send_json(c, MHD_HTTP_OK, catalog_files_json(cat));
  }
  if (!strncmp(url, "/api/files/", 11)) {
    size_t id;
    const char *rest;
    if (parse_file_url(url + 11, &id, &rest))
      return send_error(c, MHD_HTTP_BAD_REQUEST,
                        "files are named by their id (a number from /api/files), never by path");
    if (id >= cat->n) return send_error(c, MHD_HTTP_NOT_FOUND, "no file with id %zu", id);
    if (!*rest) {
      if (!is_get(method)) return wrong_method(c, method, url);
      return send_json(c, MHD_HTTP_OK, catalog_file_json(cat, id));
    }
    if (!strcmp(rest, "/tiles")) {
      if (!is_get(method)) return wrong_method(c, method, url);
      char *t;
      ih_error err = {0};
      if (catalog_tiles_json(cat, id, &t, &err))
        return send_error(c, err.code == IH_ERR_CRS ? MHD_HTTP_CONFLICT : status_of(err.code), "%s",
                          err.message);
      return send_json(c, MHD_HTTP_OK, t);
    }
    if (!strcmp(rest, "/crs")) {
      if (strcmp(method, "POST")) return wrong_method(c, method, url);
      return post_crs(s, c, rs, id);
    }
    return send_error(c, MHD_HTTP_NOT_FOUND, "no such resource");
  }
  if (!strcmp(url, "/api/area")) {
    if (is_get(method)) return send_json(c, MHD_HTTP_OK, area_get(&s->area));
    if (!strcmp(method, "PUT")) return put_area(s, c, rs);
    return wrong_method(c, method, url);
  }
  if (!strcmp(url, "/api/options")) {
    if (!is_get(method)) return wrong_method(c, method, url);
    return get_options(c);
  }
  if (!strcmp(url, "/api/styles")) { /* the ISOM colours of the preview's layers (styles.h) */
    if (!is_get(method)) return wrong_method(c, method, url);
    char *text = styles_json();
    return text ? send_json(c, MHD_HTTP_OK, text) : send_error(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "out of memory");
  }
  if (!strcmp(url, "/api/command")) {
    if (strcmp(method, "POST")) return wrong_method(c, method, url);
    return post_command(s, c, rs);
  }
  if (!strcmp(url, "/api/preview")) {
    if (strcmp(method, "POST")) return wrong_method(c, method, url);
    return post_preview(s, c, rs);
  }
  if (!strcmp(url, "/api/generate")) {
    if (strcmp(method, "POST")) return wrong_method(c, method, url);
    return post_generate(s, c, rs);
  }
  if (!strcmp(url, "/api/generate/cancel")) {
    if (strcmp(method, "POST")) return wrong_method(c, method, url);
    return post_generate_cancel(s, c);
  }
  if (!strcmp(url, "/api/status")) {
    if (!is_get(method)) return wrong_method(c, method, url);
    return get_status(s, c);
  }
  return send_error(c, MHD_HTTP_NOT_FOUND, "no such API route");
}

static enum MHD_Result static_file(serve_server *s, struct MHD_Connection *c, const char *url,
                                   const char *method) {
  if (!is_get(method)) return wrong_method(c, method, url);
  int index = !strcmp(url, "/") || !strcmp(url, "/index.html");
  if (index && !authorized(s, c)) {
    static const char page[] =
        "<!doctype html><meta charset=utf-8><title>isohyp</title><h1>isohyp serve</h1>"
        "<p>Open the address with the token that <code>isohyp serve</code> printed "
        "(http://HOST:PORT/?token=...).</p>\n";
    char *t = strdup(page);
    return send_text(c, MHD_HTTP_UNAUTHORIZED, "text/html; charset=utf-8", t, sizeof page - 1);
  }
  const char *want = index ? "/index.html" : url;
  for (size_t i = 0; i < serve_asset_count; i++) {
    const serve_asset *a = &serve_assets[i];
    if (strcmp(a->path, want)) continue;
    struct MHD_Response *r =
        MHD_create_response_from_buffer(a->size, (void *)a->data, MHD_RESPMEM_PERSISTENT);
    if (!r) return MHD_NO;
    common_headers(r);
    MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, a->mime);
    MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, index ? "no-store" : "no-cache");
    if (index)
      MHD_add_response_header(
          r, "Content-Security-Policy",
          "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
          "img-src 'self' data: blob: http: https:; connect-src 'self'; frame-ancestors 'none'; "
          "base-uri 'none'; form-action 'none'");
    enum MHD_Result q = MHD_queue_response(c, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return q;
  }
  return send_error(c, MHD_HTTP_NOT_FOUND, "no such file (the server serves only its own app)");
}

static enum MHD_Result handler(void *cls, struct MHD_Connection *c, const char *url,
                               const char *method, const char *version, const char *upload,
                               size_t *upload_size, void **con_cls) {
  (void)version;
  serve_server *s = cls;
  req_state *rs = *con_cls;
  if (!rs) {
    rs = calloc(1, sizeof *rs);
    if (!rs) return MHD_NO;
    *con_cls = rs;
    rs->t0 = ih_now_seconds();
    int is_api = !strncmp(url, "/api/", 5) || !strcmp(url, "/api");
    if (!host_ok(s, c)) {
      rs->answered = 1;
      return send_error(c, MHD_HTTP_FORBIDDEN, "this server answers only to a loopback host name");
    }
    if (is_api && !authorized(s, c)) {
      rs->answered = 1;
      return send_error(c, MHD_HTTP_UNAUTHORIZED,
                        "a valid access token is needed (Authorization: Bearer TOKEN or ?token=)");
    }
    const char *cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    if (cl && (strlen(cl) > 12 || strtoull(cl, NULL, 10) > SERVE_MAX_BODY)) {
      rs->answered = 1;
      return send_error(c, MHD_HTTP_CONTENT_TOO_LARGE, "the request body is larger than %zu bytes",
                        SERVE_MAX_BODY);
    }
    return MHD_YES;
  }
  if (*upload_size) {
    size_t n = *upload_size;
    *upload_size = 0;
    if (ih_now_seconds() - rs->t0 > SERVE_BODY_SECONDS) return MHD_NO; /* a body trickling in */
    if (rs->answered || rs->too_big) return MHD_YES;
    if (rs->len + n > SERVE_MAX_BODY) {
      rs->too_big = 1;
      free(rs->body);
      rs->body = NULL;
      rs->len = rs->cap = 0;
      return MHD_YES;
    }
    if (rs->len + n > rs->cap) {
      size_t cap = rs->cap ? rs->cap : 4096;
      while (cap < rs->len + n) cap *= 2;
      char *nb = realloc(rs->body, cap);
      if (!nb) {
        rs->too_big = 1;
        return MHD_YES;
      }
      rs->body = nb;
      rs->cap = cap;
    }
    memcpy(rs->body + rs->len, upload, n);
    rs->len += n;
    return MHD_YES;
  }
  if (rs->answered) return MHD_YES;
  rs->answered = 1;
  if (rs->too_big)
    return send_error(c, MHD_HTTP_CONTENT_TOO_LARGE, "the request body is larger than %zu bytes",
                      SERVE_MAX_BODY);
  if (!strncmp(url, "/api/", 5) || !strcmp(url, "/api")) return api(s, c, url, method, rs);
  return static_file(s, c, url, method);
}

static void completed(void *cls, struct MHD_Connection *c, void **con_cls,
                      enum MHD_RequestTerminationCode toe) {
  (void)cls, (void)c, (void)toe;
  req_state *rs = *con_cls;
  if (rs) {
    free(rs->body);
    free(rs);
  }
  *con_cls = NULL;
}

/* ---- start / stop ---- */

ih_status serve_make_token(char *token, ih_error *err) {
  unsigned char raw[SERVE_TOKEN_HEX / 2];
  int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ih_fail(err, IH_ERR_IO, "/dev/urandom: %s", strerror(errno));
  size_t got = 0;
  while (got < sizeof raw) {
    ssize_t n = read(fd, raw + got, sizeof raw - got);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      close(fd);
      return ih_fail(err, IH_ERR_IO, "/dev/urandom: short read");
    }
    got += (size_t)n;
  }
  close(fd);
  for (size_t i = 0; i < sizeof raw; i++) snprintf(token + 2 * i, 3, "%02x", raw[i]);
  return IH_OK;
}

static void mhd_log(void *cls, const char *fmt, va_list ap) {
  (void)cls;
  fprintf(stderr, "isohyp serve: ");
  vfprintf(stderr, fmt, ap);
}

/* Connections: at most SERVE_MAX_CONNECTIONS, and fewer than the descriptors this process
 * may open (the soft limit is raised to the hard one first), keeping some for the files
 * the jobs read and write; one address may hold half of them, so that one client cannot
 * lock the others out (behind one loopback address, idle connections are closed after
 * SERVE_IDLE_SECONDS without a byte either way). */
static unsigned connection_limit(void) {
  struct rlimit rl;
  if (getrlimit(RLIMIT_NOFILE, &rl)) return 256;
  if (rl.rlim_cur < rl.rlim_max) {
    struct rlimit up = {rl.rlim_max, rl.rlim_max};
    if (up.rlim_cur == RLIM_INFINITY || up.rlim_cur > 65536) up.rlim_cur = 65536;
    if (setrlimit(RLIMIT_NOFILE, &up) == 0) rl.rlim_cur = up.rlim_cur;
  }
  rlim_t room = rl.rlim_cur > 256 ? rl.rlim_cur - 128 : rl.rlim_cur / 2;
  return room < SERVE_MAX_CONNECTIONS ? (unsigned)room : SERVE_MAX_CONNECTIONS;
}

/* How far serve_start got: what serve_unwind has to undo. */
typedef enum serve_step { SERVE_UP_STATE, SERVE_UP_JOBS, SERVE_UP_DAEMON } serve_step;

/* The one way down, for a failed start and for serve_stop: in reverse order of set-up,
 * except that the job threads stop before the daemon (running jobs go stale and their
 * streams end, so that the daemon's connection threads can finish). Then the preview
 * cache, the Generate slot's mutex, the area, the output folder's handle, the server. */
static void serve_unwind(serve_server *s, serve_step reached) {
  if (reached >= SERVE_UP_JOBS) jobs_stop(&s->jobs);
  if (reached >= SERVE_UP_DAEMON) MHD_stop_daemon(s->daemon);
  preview_cache_free(&s->cache);
  pthread_mutex_destroy(&s->slot.mu);
  area_free(&s->area);
  if (s->out_fd >= 0) close(s->out_fd);
  free(s);
}

ih_status serve_start(const serve_config *cfg, serve_server **out, int *port_out, ih_error *err) {
  *out = NULL;
  struct sockaddr_storage ss;
  memset(&ss, 0, sizeof ss);
  int v6 = 0, loopback = 0;
  struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
  struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
  if (cfg->port < 0 || cfg->port > 65535) return ih_fail(err, IH_ERR_ARG, "bad port %d", cfg->port);
  if (inet_pton(AF_INET, cfg->host, &a4->sin_addr) == 1) {
    a4->sin_family = AF_INET;
    a4->sin_port = htons((uint16_t)cfg->port);
    loopback = (ntohl(a4->sin_addr.s_addr) >> 24) == 127;
  } else if (inet_pton(AF_INET6, cfg->host, &a6->sin6_addr) == 1) {
    a6->sin6_family = AF_INET6;
    a6->sin6_port = htons((uint16_t)cfg->port);
    v6 = 1;
    loopback = IN6_IS_ADDR_LOOPBACK(&a6->sin6_addr);
  } else {
    return ih_fail(err, IH_ERR_ARG, "--host wants a numeric IPv4 or IPv6 address, not '%s'",
                   cfg->host);
  }
  serve_server *s = calloc(1, sizeof *s);
  if (!s) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  s->cfg = *cfg;
  s->loopback = loopback;
  s->out_fd = -1;
  snprintf(s->host_name, sizeof s->host_name, v6 ? "[%s]" : "%s", cfg->host);
  area_init(&s->area);
  pthread_mutex_init(&s->slot.mu, NULL);
  preview_cache_init(&s->cache);
  serve_step reached = SERVE_UP_STATE;
  ih_status st = IH_OK;
  if ((st = outdir_open(cfg->out_dir, &s->out_fd, err))) goto fail;
  int swept = generate_sweep_partials(s->out_fd);
  if (swept)
    fprintf(stderr, "isohyp serve: removed %d unfinished map folder%s left in %s by a server "
                    "that was stopped\n", swept, swept > 1 ? "s" : "", cfg->out_dir);
  char warn[600];
  area_load(&s->area, s->out_fd, cfg->out_dir, warn, sizeof warn, err);
  if (warn[0]) fprintf(stderr, "isohyp serve: warning: %s\n", warn);
  if (jobs_start(&s->jobs, 2)) {
    st = ih_fail(err, IH_ERR_NOMEM, "cannot start the job threads");
    goto fail;
  }
  reached = SERVE_UP_JOBS;
  unsigned flags = MHD_USE_THREAD_PER_CONNECTION | MHD_USE_POLL_INTERNAL_THREAD | MHD_USE_ERROR_LOG;
  if (v6) flags |= MHD_USE_IPv6;
  unsigned limit = connection_limit();
  s->daemon = MHD_start_daemon(
      flags, (uint16_t)cfg->port, NULL, NULL, handler, s, MHD_OPTION_EXTERNAL_LOGGER, mhd_log,
      NULL, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss, MHD_OPTION_NOTIFY_COMPLETED, completed,
      s, MHD_OPTION_CONNECTION_LIMIT, limit, MHD_OPTION_PER_IP_CONNECTION_LIMIT,
      limit / 2, MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)SERVE_IDLE_SECONDS,
      MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned)1024, MHD_OPTION_THREAD_STACK_SIZE,
      (size_t)(1 << 20), MHD_OPTION_END);
  if (!s->daemon) {
    st = ih_fail(err, IH_ERR_IO, "cannot listen on %s port %d (in use?)", cfg->host, cfg->port);
    goto fail;
  }
  const union MHD_DaemonInfo *info = MHD_get_daemon_info(s->daemon, MHD_DAEMON_INFO_BIND_PORT);
  s->port = info ? info->port : cfg->port;
  *port_out = s->port;
  *out = s;
  return IH_OK;
fail:
  serve_unwind(s, reached);
  return st;
}

void serve_stop(serve_server *s) {
  if (s) serve_unwind(s, SERVE_UP_DAEMON);
}
