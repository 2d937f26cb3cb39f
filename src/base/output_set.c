/* src/base/output_set.c: temporaries named in one way, registered for a signal handler,
 * swept after a kill, and output sets committed together (see output_set.h). */
#define _DEFAULT_SOURCE
#include "base/output_set.h"

#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"

#define TEMP_TAG ".isohyp-"

/* ---- names -------------------------------------------------------------------------- */

/* If base (a file name) is a temporary name, the length of the original name inside it
 * (after the leading '.'), else 0. Form: "." ROOT ".isohyp-" PID "-" SEQ [EXT]. With pid
 * the pid parsed from it. */
static size_t temp_root(const char *base, long *pid) {
  if (base[0] != '.') return 0;
  const char *tag = NULL;
  for (const char *p = strstr(base + 1, TEMP_TAG); p; p = strstr(p + 1, TEMP_TAG)) tag = p;
  if (!tag || tag == base + 1) return 0;
  const char *q = tag + strlen(TEMP_TAG);
  char *end;
  long v = strtol(q, &end, 10);
  if (end == q || *end != '-' || v <= 0) return 0;
  q = end + 1;
  strtol(q, &end, 10);
  if (end == q) return 0;
  size_t root_len = (size_t)(tag - (base + 1));
  const char *dot = NULL; /* the root's extension must be what follows, or nothing */
  for (size_t k = 1; k < root_len; k++)
    if (base[1 + k] == '.') dot = base + 1 + k;
  size_t ext_len = dot ? (size_t)(tag - dot) : 0;
  if (*end && (!dot || strlen(end) != ext_len || strncmp(end, dot, ext_len))) return 0;
  if (pid) *pid = v;
  return root_len;
}

ih_status ih__temp_name(const char *final_path, char *out, size_t cap, ih_error *err) {
  static atomic_ulong seq;
  const char *slash = strrchr(final_path, '/');
  size_t dir_len = slash ? (size_t)(slash - final_path) + 1 : 0;
  const char *base = final_path + dir_len;
  if (!*base) return ih_fail(err, IH_ERR_ARG, "%s: wants a file name, not a folder", final_path);
  size_t root_len = temp_root(base, NULL);
  const char *root = root_len ? base + 1 : base;
  if (!root_len) root_len = strlen(base);
  const char *ext = NULL;
  for (size_t k = 1; k < root_len; k++)
    if (root[k] == '.') ext = root + k;
  int ext_len = ext ? (int)(root + root_len - ext) : 0;
  int n = snprintf(out, cap, "%.*s.%.*s" TEMP_TAG "%ld-%lu%.*s", (int)dir_len, final_path,
                   (int)root_len, root, (long)getpid(), (unsigned long)++seq, ext_len,
                   ext ? ext : "");
  if (n < 0 || (size_t)n >= cap) return ih_fail(err, IH_ERR_ARG, "%s: the path is too long", final_path);
  return IH_OK;
}

/* ---- the registry --------------------------------------------------------------------
 * A list of nodes that only grows (nodes are reused, never freed), so that a signal
 * handler can walk it at any moment: state FREE, CLAIMED (being filled), FILE or DIR. */

enum { FREE, CLAIMED, IS_FILE, IS_DIR };

struct ih__temp {
  atomic_int state;
  struct ih__temp *next;
  char path[IH_PATH_MAX];
};

static _Atomic(struct ih__temp *) registry;

ih__temp *ih__temp_register(const char *path, int is_dir) {
  if (strlen(path) >= IH_PATH_MAX) return NULL;
  struct ih__temp *t = NULL;
  for (struct ih__temp *p = atomic_load(&registry); p && !t; p = p->next) {
    int expect = FREE;
    if (atomic_compare_exchange_strong(&p->state, &expect, CLAIMED)) t = p;
  }
  if (!t) {
    if (!(t = calloc(1, sizeof *t))) return NULL;
    atomic_init(&t->state, CLAIMED);
    t->next = atomic_load(&registry);
    while (!atomic_compare_exchange_weak(&registry, &t->next, t)) {
    }
  }
  strcpy(t->path, path);
  atomic_store(&t->state, is_dir ? IS_DIR : IS_FILE);
  return t;
}

void ih__temp_release(ih__temp *t) {
  if (t) atomic_store(&t->state, FREE);
}

void ih__temp_unlink_all(void) {
  for (int pass = 0; pass < 2; pass++)
    for (struct ih__temp *p = atomic_load(&registry); p; p = p->next) {
      int s = atomic_load(&p->state);
      if (pass == 0 && s == IS_FILE) unlink(p->path);
      if (pass == 1 && s == IS_DIR) rmdir(p->path);
    }
}

/* ---- one file ------------------------------------------------------------------------- */

ih_status ih__temp_file_begin(ih__temp_file *t, const char *final_path, ih_error *err) {
  t->final_path = final_path;
  t->reg = NULL;
  ih_status st = ih__temp_name(final_path, t->path, sizeof t->path, err);
  if (st) return st;
  unlink(t->path); /* a name of this pid and sequence can only be a dead process's */
  t->reg = ih__temp_register(t->path, 0);
  return IH_OK;
}

ih_status ih__temp_file_commit(ih__temp_file *t, ih_error *err) {
  if (rename(t->path, t->final_path) != 0) {
    int e = errno;
    ih__temp_file_discard(t);
    return ih_fail(err, IH_ERR_IO, "%s: cannot rename %s into place: %s", t->final_path, t->path,
                   strerror(e));
  }
  ih__temp_release(t->reg);
  t->reg = NULL;
  return IH_OK;
}

void ih__temp_file_discard(ih__temp_file *t) {
  unlink(t->path);
  ih__temp_release(t->reg);
  t->reg = NULL;
}

/* ---- sweeping after a kill ----------------------------------------------------------- */

static int pid_alive(long pid) {
  if (pid == (long)getpid()) return 1;
  return kill((pid_t)pid, 0) == 0 || errno != ESRCH;
}

void ih__remove_tree(const char *path) {
  struct stat sb;
  if (lstat(path, &sb)) return;
  if (!S_ISDIR(sb.st_mode)) {
    unlink(path);
    return;
  }
  DIR *d = opendir(path);
  if (d) {
    struct dirent *e;
    char full[IH_PATH_MAX];
    while ((e = readdir(d)))
      if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
          snprintf(full, sizeof full, "%s/%s", path, e->d_name) < (int)sizeof full)
        ih__remove_tree(full);
    closedir(d);
  }
  rmdir(path);
}

/* The PID in an entry's name that marks it as one of ours (0: not one), by its pattern. */
typedef long (*entry_pid_fn)(const char *name, const void *pattern);

/* Remove the entries of dir whose PID (by entry_pid) is no longer a process. */
static int sweep_dir(const char *dir, entry_pid_fn entry_pid, const void *pattern) {
  DIR *d = opendir(dir);
  if (!d) return 0;
  int removed = 0;
  struct dirent *e;
  char full[IH_PATH_MAX];
  while ((e = readdir(d))) {
    long pid = entry_pid(e->d_name, pattern);
    if (pid <= 0 || pid_alive(pid) || snprintf(full, sizeof full, "%s/%s", dir, e->d_name) >= (int)sizeof full)
      continue;
    ih__remove_tree(full);
    removed++;
  }
  closedir(d);
  return removed;
}

/* A temporary of the file named base (ih__temp_name's form). */
static long temp_pid(const char *name, const void *pattern) {
  const char *base = pattern;
  size_t base_len = strlen(base);
  long pid = 0;
  if (temp_root(name, &pid) != base_len || strncmp(name + 1, base, base_len)) return 0;
  return pid;
}

int ih__temp_sweep(const char *final_path) {
  const char *slash = strrchr(final_path, '/');
  size_t dir_len = slash ? (size_t)(slash - final_path) : 0;
  const char *base = slash ? slash + 1 : final_path;
  char dir[IH_PATH_MAX];
  if (!*base || dir_len >= sizeof dir) return 0;
  if (slash) {
    memcpy(dir, final_path, dir_len ? dir_len : 1);
    dir[dir_len ? dir_len : 1] = '\0';
  } else {
    strcpy(dir, ".");
  }
  return sweep_dir(dir, temp_pid, base);
}

/* prefix followed by a PID and nothing else. */
static long prefix_pid(const char *name, const void *pattern) {
  const char *prefix = pattern;
  size_t pl = strlen(prefix);
  const char *q = name + pl;
  if (strncmp(name, prefix, pl) || !*q || strspn(q, "0123456789") != strlen(q) || strlen(q) > 18) return 0;
  return strtol(q, NULL, 10);
}

int ih__sweep_dead(const char *dir, const char *prefix) { return sweep_dir(dir, prefix_pid, prefix); }

/* ---- output sets ---------------------------------------------------------------------- */

struct ih__output_item {
  char *final_path;
  ih__temp_file tmp;
};

void ih__output_set_init(ih__output_set *s) { memset(s, 0, sizeof *s); }

ih_status ih__output_set_add(ih__output_set *s, const char *final_path, const char **tmp_path,
                            ih_error *err) {
  if (s->n == s->cap) {
    size_t cap = s->cap ? 2 * s->cap : 4;
    struct ih__output_item **ni = realloc(s->items, cap * sizeof *ni);
    if (!ni) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    s->items = ni;
    s->cap = cap;
  }
  /* each item in its own block: the temporary paths handed out stay where they are when
   * the list grows */
  struct ih__output_item *it = malloc(sizeof *it);
  if (!it) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  if (!(it->final_path = strdup(final_path))) {
    free(it);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  ih_status st = ih__temp_file_begin(&it->tmp, it->final_path, err);
  if (st) {
    free(it->final_path);
    free(it);
    return st;
  }
  s->items[s->n++] = it;
  *tmp_path = it->tmp.path;
  return IH_OK;
}

static void set_free(ih__output_set *s) {
  for (size_t k = 0; k < s->n; k++) {
    free(s->items[k]->final_path);
    free(s->items[k]);
  }
  free(s->items);
  memset(s, 0, sizeof *s);
}

ih_status ih__output_set_commit(ih__output_set *s, ih_error *err) {
  ih_status st = IH_OK;
  struct stat sb;
  for (size_t k = 0; k < s->n && !st; k++)
    if (lstat(s->items[k]->tmp.path, &sb) != 0)
      st = ih_fail(err, IH_ERR_IO, "%s: was not written", s->items[k]->final_path);
    else if (stat(s->items[k]->final_path, &sb) == 0 && S_ISDIR(sb.st_mode))
      st = ih_fail(err, IH_ERR_IO, "%s: is a folder", s->items[k]->final_path);
  size_t k = 0;
  for (; k < s->n && !st; k++) st = ih__temp_file_commit(&s->items[k]->tmp, err);
  for (; k < s->n; k++) ih__temp_file_discard(&s->items[k]->tmp);
  set_free(s);
  return st;
}

void ih__output_set_abort(ih__output_set *s) {
  for (size_t k = 0; k < s->n; k++) ih__temp_file_discard(&s->items[k]->tmp);
  set_free(s);
}
