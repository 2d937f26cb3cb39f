/* src/base/output_set.h: how isohyp writes files so that a failure or a signal leaves
 * either the old file or the complete new one, never a mix and never a leftover.
 *
 * One naming scheme for every temporary file: the temporary of DIR/NAME.EXT is
 * DIR/.NAME.EXT.isohyp-PID-SEQ.EXT (the extension repeated at the end, because GDAL picks
 * some drivers by it); the temporary of a temporary has the same form for the original
 * NAME.EXT, so that ih_temp_sweep finds every one.
 *
 * A process-wide registry of the temporaries that exist now: a program's signal handler
 * (the library installs none) calls ih_temp_unlink_all, which uses only async-signal-safe
 * calls (unlink, rmdir). ih_temp_sweep removes the temporaries of a path whose process is
 * gone (after SIGKILL).
 *
 * An output set commits several outputs together: each final path gets a temporary;
 * the writers write the temporaries; commit renames all of them into place, abort
 * removes all of them. */
#ifndef IH_OUTPUT_SET_H
#define IH_OUTPUT_SET_H

#include <stddef.h>

#include "isohyp/error.h"

typedef struct ih_temp ih_temp; /* one registered temporary */

/* The temporary name of final_path for this process (a new SEQ each call) into out.
 * IH_ERR_ARG when it does not fit in cap. */
ih_status ih_temp_name(const char *final_path, char *out, size_t cap, ih_error *err);
/* Register path (a file, or with is_dir a folder that only registered files fill) as a
 * temporary to remove on a signal. NULL when out of memory (the file is then not removed
 * on a signal; nothing else changes). */
ih_temp *ih_temp_register(const char *path, int is_dir);
/* path is no longer a temporary (renamed into place or removed). NULL is ignored. */
void ih_temp_release(ih_temp *t);
/* Remove every registered temporary: files first, then folders. Async-signal-safe. */
void ih_temp_unlink_all(void);

/* The common case of a writer of one file: a registered temporary name for final_path,
 * then either rename it into place or remove it. */
typedef struct ih_temp_file {
  char path[4096];
  const char *final_path;
  ih_temp *reg;
} ih_temp_file;
ih_status ih_temp_file_begin(ih_temp_file *t, const char *final_path, ih_error *err);
ih_status ih_temp_file_commit(ih_temp_file *t, ih_error *err); /* rename; on failure removes */
void ih_temp_file_discard(ih_temp_file *t);                    /* unlink */

/* Remove the temporaries of final_path (files, or folders and the files in them, named
 * as ih_temp_name names them, next to final_path) left by processes that no longer
 * exist. Returns how many were removed. */
int ih_temp_sweep(const char *final_path);

/* Several outputs committed together. */
typedef struct ih_output_set {
  struct ih_output_item *items;
  size_t n, cap;
} ih_output_set;
void ih_output_set_init(ih_output_set *s);
/* Register final_path; *tmp_path is where to write it (valid until commit or abort). */
ih_status ih_output_set_add(ih_output_set *s, const char *final_path, const char **tmp_path,
                            ih_error *err);
/* Rename every temporary into place (in the order added), then free the set. A temporary
 * that is missing (its writer did not run) or a final path that is a folder fails the
 * commit before anything is renamed;
 * on failure every temporary not yet renamed is removed. */
ih_status ih_output_set_commit(ih_output_set *s, ih_error *err);
/* Remove every temporary and free the set. */
void ih_output_set_abort(ih_output_set *s);

#endif
