/* src/server/outdir.h: writing under the server's output folder (--out) without following a
 * link planted there: every file is created through a handle on the folder (openat and
 * friends) with O_CREAT | O_EXCL | O_NOFOLLOW, replaced by renameat (which replaces a link
 * rather than writing through it), and the server's private folders are made with mkdirat
 * under a name no one else holds. See outdir.c. */
#ifndef IH_SERVER_OUTDIR_H
#define IH_SERVER_OUTDIR_H

#include <stddef.h>

#include "isohyp/error.h"

/* Make the folder if missing and open a handle on it (*fd, O_DIRECTORY | O_CLOEXEC). */
ih_status outdir_open(const char *path, int *fd, ih_error *err);

/* Create name in dirfd (it must not exist: O_CREAT | O_EXCL | O_NOFOLLOW, mode 0644) holding
 * text and a newline. `shown` names the file in messages. On failure nothing is left. */
ih_status outdir_write_new(int dirfd, const char *name, const char *text, const char *shown,
                           ih_error *err);

/* Replace name in dirfd by a file holding text and a newline: written under a fresh
 * temporary name (.NAME.tmp-PID-RANDOM, created exclusively) and renamed over name. */
ih_status outdir_replace(int dirfd, const char *name, const char *text, const char *shown,
                         ih_error *err);

/* n random lowercase hex digits into hex (n + 1 bytes). */
void outdir_random_hex(char *hex, size_t n);

/* Remove the folder name in dirfd and the plain entries in it, never following a link
 * (a link in it is removed, not its target; a link named name is left alone). 0 when it is
 * gone. */
int outdir_remove_tree(int dirfd, const char *name);

#endif
