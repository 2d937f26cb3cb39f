/* src/base/output_set.h: how isohyp writes files so that a failure or a signal leaves
 * either the old file or the complete new one, never a mix and never a leftover.
 *
 * One naming scheme for every temporary file: the temporary of DIR/NAME.EXT is
 * DIR/.NAME.EXT.isohyp-PID-SEQ.EXT (the extension repeated at the end, because GDAL picks
 * some drivers by it); the temporary of a temporary has the same form for the original
 * NAME.EXT, so that ih__temp_sweep finds every one.
 *
 * A process-wide registry of the temporaries that exist now: a program's signal handler
 * (the library installs none) calls ih__temp_unlink_all, which uses only async-signal-safe
 * calls (unlink, rmdir). ih__temp_sweep removes the temporaries of a path whose process is
 * gone (after SIGKILL).
 *
 * An output set commits several outputs together: each final path gets a temporary;
 * the writers write the temporaries; commit renames all of them into place, abort
 * removes all of them. Library-private (ih__ names): the CLI and the library use it. */
#ifndef IH_OUTPUT_SET_H
#define IH_OUTPUT_SET_H

#include <stddef.h>

#include "isohyp/error.h"

typedef struct ih__temp ih__temp; /* one registered temporary */

/* The temporary name of final_path for this process (a new SEQ each call) into out.
 * IH_ERR_ARG when it does not fit in cap. */
ih_status ih__temp_name(const char *final_path, char *out, size_t cap, ih_error *err);
/* Register path (a file, or with is_dir a folder that only registered files fill) as a
 * temporary to remove on a signal. NULL when out of memory (the file is then not removed
 * on a signal; nothing else changes). */
ih__temp *ih__temp_register(const char *path, int is_dir);
/* path is no longer a temporary (renamed into place or removed). NULL is ignored. */
void ih__temp_release(ih__temp *t);
/* Remove every registered temporary: files first, then folders. Async-signal-safe. */
void ih__temp_unlink_all(void);

/* The common case of a writer of one file: a registered temporary name for final_path,
 * then either rename it into place or remove it. */
typedef struct ih__temp_file {
  char path[4096];
  const char *final_path;
  ih__temp *reg;
} ih__temp_file;
ih_status ih__temp_file_begin(ih__temp_file *t, const char *final_path, ih_error *err);
ih_status ih__temp_file_commit(ih__temp_file *t, ih_error *err); /* rename; on failure removes */
void ih__temp_file_discard(ih__temp_file *t);                    /* unlink */

/* Remove the temporaries of final_path (files, or folders and the files in them, named
 * as ih__temp_name names them, next to final_path) left by processes that no longer
 * exist. Returns how many were removed. */
int ih__temp_sweep(const char *final_path);

/* Remove path and, when it is a folder, everything below it (links are removed, not
 * followed). Quiet: what cannot be removed stays. */
void ih__remove_tree(const char *path);
/* Remove the entries of dir named prefix followed by a PID (decimal digits and nothing
 * after them) whose process no longer exists (kill(PID, 0) fails with ESRCH; this
 * process counts as alive), folders with all below them: the private folders a kill -9
 * left (a unit's .NAME.tmp-PID, src/cluster/unit_run.c; a map's .NAME.units-PID,
 * src/pipeline/map_units.c). Returns how many were removed. */
int ih__sweep_dead(const char *dir, const char *prefix);

/* Several outputs committed together. */
typedef struct ih__output_set {
  struct ih__output_item **items;
  size_t n, cap;
} ih__output_set;
void ih__output_set_init(ih__output_set *s);
/* Register final_path; *tmp_path is where to write it (valid until commit or abort). */
ih_status ih__output_set_add(ih__output_set *s, const char *final_path, const char **tmp_path,
                            ih_error *err);
/* Rename every temporary into place (in the order added), then free the set. A temporary
 * that is missing (its writer did not run) or a final path that is a folder fails the
 * commit before anything is renamed;
 * on failure every temporary not yet renamed is removed. */
ih_status ih__output_set_commit(ih__output_set *s, ih_error *err);
/* Remove every temporary and free the set. */
void ih__output_set_abort(ih__output_set *s);

#endif
