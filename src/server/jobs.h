/* src/server/jobs.h: the server's heavy work, off the request threads.
 *
 * A small job queue: a few worker threads take jobs in order; a job's work may itself run
 * on several threads (ih_parallel_for). Each job has a stream of Server-Sent Events
 * (text/event-stream, "event: NAME\ndata: JSON\n\n") that the HTTP response reads while
 * the job writes it.
 *
 * Staleness: every job has a kind (JOB_PREVIEW, ...). Submitting a job bumps its kind's
 * generation; a job whose generation is no longer the current one is stale, and so is a
 * job whose client went away or whose server is stopping. job_progress(), an
 * ih_progress_fn, reports progress events and returns non-zero for a stale job, which
 * makes the library stop with IH_ERR_CANCELLED; a stale job still queued never starts.
 * A cancelled job ends its stream with "event: cancelled".
 *
 * Lifetime: a job is reference-counted: one reference for the queue/worker, one for the
 * HTTP stream; the last job_release() frees it (and its argument, with free_arg).
 */
#ifndef IH_SERVER_JOBS_H
#define IH_SERVER_JOBS_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

typedef enum job_kind { JOB_PREVIEW = 0, JOB_GENERATE, JOB_KINDS } job_kind;

typedef struct serve_job serve_job;
typedef struct serve_jobs serve_jobs;

/* The work: runs on a worker thread; reports through job_event / job_progress. Its
 * return value is ignored (the events say what happened). */
typedef void (*job_fn)(serve_job *job, void *arg);

struct serve_jobs {
  pthread_mutex_t mu;
  pthread_cond_t cv;
  serve_job *head, *tail; /* queued, not started */
  pthread_t *workers;
  int nworkers;
  int stopping;
  uint64_t gen[JOB_KINDS];
  uint64_t cancelled[JOB_KINDS]; /* the generation cancelled on request (jobs_cancel) */
  uint64_t next_id;
  size_t max_buffer; /* the most SSE text a stream holds unread: 256 MiB
                      * (ISOHYP_SERVE_STREAM_MAX may set less, for the tests) */
};

struct serve_job {
  serve_jobs *owner;
  job_kind kind;
  uint64_t gen, id;
  job_fn fn;
  void *arg;
  void (*free_arg)(void *);
  pthread_mutex_t mu;
  pthread_cond_t cv;
  char *buf;            /* SSE text written, not yet read: buf[sent..len) */
  size_t len, cap, sent;
  int done;             /* no more events will come */
  int final_sent;       /* a "result" or "error" event was written */
  int gone;             /* the client went away */
  int refs;
  double last_progress; /* monotonic seconds of the last progress event */
  double last_read;     /* monotonic seconds of the last bytes handed to the stream */
  char stage[32];
  serve_job *next;
};

/* Start nworkers worker threads. 0 on success. */
int jobs_start(serve_jobs *q, int nworkers);
/* Stop: stale every job, wake every stream, join the workers. */
void jobs_stop(serve_jobs *q);

/* Queue a job; it becomes the current one of its kind (older ones go stale). Returns the
 * job with a reference for the caller (the stream), or NULL when out of memory (arg is
 * then freed with free_arg). */
serve_job *jobs_submit(serve_jobs *q, job_kind kind, job_fn fn, void *arg,
                       void (*free_arg)(void *));

/* Cancel the current job of a kind, if any: it goes stale, and its stream ends with
 * "cancelled" {"reason": "cancelled on request"}. */
void jobs_cancel(serve_jobs *q, job_kind kind);

/* 1 when the job should stop. */
int job_stale(serve_job *job);
/* Append an event; data is one line of JSON (no newline). The job's last event should be
 * "result" or "error"; a job that ends without either ends with "cancelled". An event
 * is written whole or not at all: a "result" or "error" that does not fit the stream's
 * buffer (max_buffer) becomes an "error" event that says how large it was; a progress
 * event that does not fit is dropped. */
void job_event(serve_job *job, const char *name, const char *data);
/* An "error" event {"message": ..., "code": ...} from a library error. */
struct ih_error;
void job_send_error(serve_job *job, const struct ih_error *e);
/* An ih_progress_fn (user = the job): a "progress" event at most every 100 ms and at the
 * end; returns 1 when the job is stale. */
int job_progress(void *user, uint64_t done, uint64_t total);
/* The job's stage for its progress events ("reading", "smoothing", ...). */
void job_stage(serve_job *job, const char *stage);

/* Read SSE text for the HTTP response into buf (at most max bytes), waiting up to about
 * a second for some. Returns the bytes copied, 0 when nothing came yet (a keep-alive
 * comment is sent every 15 s), -1 at the end of the stream. */
long job_read(serve_job *job, char *buf, size_t max);
/* The client went away: the job goes stale. */
void job_client_gone(serve_job *job);
void job_release(serve_job *job);

#endif
