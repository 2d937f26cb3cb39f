/* src/server/jobs.c: the job queue, SSE streams and staleness of `isohyp serve` (jobs.h). */
#include "isohyp/parallel.h"
#include "server/jobs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "isohyp/error.h"
#include "server/json.h"

#define SSE_MAX_BUFFER ((size_t)256 << 20) /* a stream no one reads stops growing here */
/* a comment line on a quiet stream, well within the server's idle timeout (server.h) */
#define SSE_KEEPALIVE_SECONDS 10

static void job_free(serve_job *j) {
  if (j->free_arg) j->free_arg(j->arg);
  free(j->buf);
  pthread_mutex_destroy(&j->mu);
  pthread_cond_destroy(&j->cv);
  free(j);
}

void job_release(serve_job *j) {
  if (!j) return;
  pthread_mutex_lock(&j->mu);
  int last = --j->refs == 0;
  pthread_mutex_unlock(&j->mu);
  if (last) job_free(j);
}

int job_stale(serve_job *j) {
  serve_jobs *q = j->owner;
  pthread_mutex_lock(&q->mu);
  int stale = q->stopping || q->gen[j->kind] != j->gen;
  pthread_mutex_unlock(&q->mu);
  if (!stale) {
    pthread_mutex_lock(&j->mu);
    stale = j->gone;
    pthread_mutex_unlock(&j->mu);
  }
  return stale;
}

/* Room for n more bytes (the buffer starts over once everything in it was read)? */
static int room_locked(serve_job *j, size_t n) {
  if (j->sent > 0 && j->sent == j->len) j->sent = j->len = 0; /* all read: start over */
  if (j->len + n > j->owner->max_buffer) return 0;
  if (j->len + n > j->cap) {
    size_t cap = j->cap ? j->cap : 4096;
    while (cap < j->len + n) cap *= 2;
    char *nb = realloc(j->buf, cap);
    if (!nb) return 0;
    j->buf = nb;
    j->cap = cap;
  }
  return 1;
}

static void put_locked(serve_job *j, const char *s, size_t n) {
  memcpy(j->buf + j->len, s, n);
  j->len += n;
}

/* One whole event, or nothing (0). */
static int event_locked(serve_job *j, const char *name, const char *data) {
  size_t nn = strlen(name), nd = strlen(data);
  if (!room_locked(j, 7 + nn + 7 + nd + 2)) return 0;
  put_locked(j, "event: ", 7);
  put_locked(j, name, nn);
  put_locked(j, "\ndata: ", 7);
  put_locked(j, data, nd);
  put_locked(j, "\n\n", 2);
  return 1;
}

void job_event(serve_job *j, const char *name, const char *data) {
  int final = !strcmp(name, "result") || !strcmp(name, "error");
  pthread_mutex_lock(&j->mu);
  if (!j->done) {
    int sent = event_locked(j, name, data);
    if (!sent && final) { /* never a result dropped in silence: say why it did not come */
      char msg[400];
      snprintf(msg, sizeof msg,
               "{\"message\":\"the %s is %.1f MiB, more than the %.1f MiB an event stream "
               "of this server holds: ask for less (a larger interval or basemap, a smaller "
               "area)\",\"code\":\"%s\"}",
               name, strlen(data) / 1048576.0, j->owner->max_buffer / 1048576.0,
               ih_status_name(IH_ERR_NOMEM));
      sent = event_locked(j, "error", msg);
    }
    if (sent && final) j->final_sent = 1;
    if (sent) pthread_cond_broadcast(&j->cv);
  }
  pthread_mutex_unlock(&j->mu);
}

void job_stage(serve_job *j, const char *stage) {
  pthread_mutex_lock(&j->mu);
  snprintf(j->stage, sizeof j->stage, "%s", stage);
  j->last_progress = 0; /* the next progress call reports at once */
  pthread_mutex_unlock(&j->mu);
}

int job_progress(void *user, uint64_t done, uint64_t total) {
  serve_job *j = user;
  if (job_stale(j)) return 1;
  double t = ih_now_seconds();
  pthread_mutex_lock(&j->mu);
  int report = done >= total || t - j->last_progress >= 0.1;
  char data[160];
  if (report) {
    j->last_progress = t;
    snprintf(data, sizeof data, "{\"stage\":\"%s\",\"done\":%llu,\"total\":%llu}", j->stage,
             (unsigned long long)done, (unsigned long long)total);
  }
  pthread_mutex_unlock(&j->mu);
  if (report) job_event(j, "progress", data);
  return 0;
}

static void finish(serve_job *j) {
  pthread_mutex_lock(&j->mu);
  j->done = 1;
  pthread_cond_broadcast(&j->cv);
  pthread_mutex_unlock(&j->mu);
}

/* Why a job stopped without a result. */
static const char *cancel_reason(serve_job *j) {
  serve_jobs *q = j->owner;
  pthread_mutex_lock(&q->mu);
  int stopping = q->stopping, newer = q->gen[j->kind] != j->gen;
  int asked = q->cancelled[j->kind] == j->gen;
  pthread_mutex_unlock(&q->mu);
  return stopping ? "{\"reason\":\"the server is stopping\"}"
         : asked  ? "{\"reason\":\"cancelled on request\"}"
         : newer  ? "{\"reason\":\"a newer request replaced this one\"}"
                  : "{\"reason\":\"the client went away\"}";
}

static void *worker_main(void *vq) {
  serve_jobs *q = vq;
  for (;;) {
    pthread_mutex_lock(&q->mu);
    while (!q->head && !q->stopping) pthread_cond_wait(&q->cv, &q->mu);
    if (q->stopping) {
      pthread_mutex_unlock(&q->mu);
      return NULL;
    }
    serve_job *j = q->head;
    q->head = j->next;
    if (!q->head) q->tail = NULL;
    pthread_mutex_unlock(&q->mu);
    if (job_stale(j)) {
      job_event(j, "cancelled", cancel_reason(j));
    } else {
      j->fn(j, j->arg);
      pthread_mutex_lock(&j->mu);
      int final = j->final_sent;
      pthread_mutex_unlock(&j->mu);
      if (!final) job_event(j, "cancelled", cancel_reason(j));
    }
    finish(j);
    job_release(j);
  }
}

int jobs_start(serve_jobs *q, int nworkers) {
  memset(q, 0, sizeof *q);
  q->max_buffer = SSE_MAX_BUFFER;
  /* a smaller cap for the tests of an oversized result (tests/web/api_test.mjs) */
  const char *cap = getenv("ISOHYP_SERVE_STREAM_MAX");
  if (cap && strtoull(cap, NULL, 10) > 0 && strtoull(cap, NULL, 10) < SSE_MAX_BUFFER)
    q->max_buffer = (size_t)strtoull(cap, NULL, 10);
  pthread_mutex_init(&q->mu, NULL);
  pthread_cond_init(&q->cv, NULL);
  q->workers = calloc((size_t)nworkers, sizeof *q->workers);
  if (!q->workers) return -1;
  for (int i = 0; i < nworkers; i++) {
    if (pthread_create(&q->workers[i], NULL, worker_main, q)) {
      jobs_stop(q);
      return -1;
    }
    q->nworkers++;
  }
  return 0;
}

void jobs_stop(serve_jobs *q) {
  pthread_mutex_lock(&q->mu);
  q->stopping = 1;
  serve_job *j = q->head;
  q->head = q->tail = NULL;
  pthread_cond_broadcast(&q->cv);
  pthread_mutex_unlock(&q->mu);
  while (j) { /* never started */
    serve_job *next = j->next;
    job_event(j, "cancelled", "{\"reason\":\"the server is stopping\"}");
    finish(j);
    job_release(j);
    j = next;
  }
  for (int i = 0; i < q->nworkers; i++) pthread_join(q->workers[i], NULL);
  free(q->workers);
  q->workers = NULL;
  q->nworkers = 0;
}

serve_job *jobs_submit(serve_jobs *q, job_kind kind, job_fn fn, void *arg,
                       void (*free_arg)(void *)) {
  serve_job *j = calloc(1, sizeof *j);
  if (!j) {
    if (free_arg) free_arg(arg);
    return NULL;
  }
  j->owner = q;
  j->kind = kind;
  j->fn = fn;
  j->arg = arg;
  j->free_arg = free_arg;
  j->refs = 2;
  j->last_read = ih_now_seconds();
  snprintf(j->stage, sizeof j->stage, "queued");
  pthread_mutex_init(&j->mu, NULL);
  pthread_cond_init(&j->cv, NULL);
  pthread_mutex_lock(&q->mu);
  j->gen = ++q->gen[kind];
  j->id = ++q->next_id;
  if (q->stopping) {
    pthread_mutex_unlock(&q->mu);
    job_event(j, "cancelled", "{\"reason\":\"the server is stopping\"}");
    finish(j);
    job_release(j);
    return j;
  }
  if (q->tail)
    q->tail->next = j;
  else
    q->head = j;
  q->tail = j;
  pthread_cond_signal(&q->cv);
  pthread_mutex_unlock(&q->mu);
  return j;
}

void jobs_cancel(serve_jobs *q, job_kind kind) {
  pthread_mutex_lock(&q->mu);
  q->cancelled[kind] = q->gen[kind];
  q->gen[kind]++; /* the current job is no longer current: stale */
  pthread_mutex_unlock(&q->mu);
}

long job_read(serve_job *j, char *buf, size_t max) {
  pthread_mutex_lock(&j->mu);
  if (j->sent == j->len && !j->done) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    ts.tv_sec += 1;
    pthread_cond_timedwait(&j->cv, &j->mu, &ts);
  }
  long n;
  if (j->sent < j->len) {
    size_t k = j->len - j->sent < max ? j->len - j->sent : max;
    memcpy(buf, j->buf + j->sent, k);
    j->sent += k;
    n = (long)k;
    j->last_read = ih_now_seconds();
  } else if (j->done) {
    n = -1;
  } else if (ih_now_seconds() - j->last_read >= SSE_KEEPALIVE_SECONDS && max >= 13) {
    memcpy(buf, ": keep-alive\n", 13); /* an SSE comment line */
    n = 13;
    j->last_read = ih_now_seconds();
  } else {
    n = 0;
  }
  pthread_mutex_unlock(&j->mu);
  return n;
}

void job_client_gone(serve_job *j) {
  pthread_mutex_lock(&j->mu);
  j->gone = 1;
  pthread_cond_broadcast(&j->cv);
  pthread_mutex_unlock(&j->mu);
}

void job_send_error(serve_job *job, const ih_error *e) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_str(&w, "message", e->message[0] ? e->message : ih_status_name(e->code));
  json_w_kv_str(&w, "code", ih_status_name(e->code));
  json_w_object_end(&w);
  char *t = json_w_take(&w, NULL);
  job_event(job, "error", t ? t : "{\"message\":\"out of memory\"}");
  free(t);
}
