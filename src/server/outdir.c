/* src/server/outdir.c: writing under the server's output folder (outdir.h), as the careful
 * tools do it (POSIX openat/renameat/unlinkat; O_NOFOLLOW, O_EXCL): a file is written under
 * a name created exclusively, so a link planted at that name makes the open fail instead of
 * writing through it, and is then renamed into place, which replaces a link rather than its
 * target. */
#define _GNU_SOURCE
#include "server/outdir.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

ih_status outdir_open(const char *path, int *fd, ih_error *err) {
  *fd = -1;
  if (mkdir(path, 0777) && errno != EEXIST) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  *fd = open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (*fd < 0) return ih_fail(err, IH_ERR_IO, "%s: %s", path, strerror(errno));
  return IH_OK;
}

void outdir_random_hex(char *hex, size_t n) {
  static const char digits[] = "0123456789abcdef";
  unsigned char raw[64];
  size_t want = (n + 1) / 2 < sizeof raw ? (n + 1) / 2 : sizeof raw;
  ssize_t got = getrandom(raw, want, GRND_NONBLOCK);
  if (got < (ssize_t)want) { /* no entropy yet: the time and a counter, still unique here */
    static unsigned counter;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t v = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 30) ^ ((uint64_t)++counter << 52);
    for (size_t k = 0; k < want; k++) raw[k] = (unsigned char)(v >> (8 * (k % 8))) ^ (unsigned char)k;
  }
  for (size_t k = 0; k < n && k / 2 < want; k++)
    hex[k] = digits[k % 2 ? raw[k / 2] & 15 : raw[k / 2] >> 4];
  hex[n < 2 * want ? n : 2 * want] = '\0';
}

ih_status outdir_write_new(int dirfd, const char *name, const char *text, const char *shown,
                           ih_error *err) {
  int fd = openat(dirfd, name, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    int e = errno;
    ih_status st = ih_fail(err, IH_ERR_IO, "%s: %s", shown, strerror(e));
    errno = e; /* EEXIST: the caller may try another name */
    return st;
  }
  size_t n = strlen(text), done = 0;
  int bad = 0;
  while (!bad && done < n) {
    ssize_t w = write(fd, text + done, n - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) bad = 1;
    else done += (size_t)w;
  }
  while (!bad) {
    ssize_t w = write(fd, "\n", 1);
    if (w < 0 && errno == EINTR) continue;
    bad = w != 1;
    break;
  }
  int e = errno;
  if (close(fd) && !bad) bad = 1, e = errno;
  if (bad) {
    unlinkat(dirfd, name, 0);
    ih_fail(err, IH_ERR_IO, "%s: %s", shown, strerror(e ? e : EIO));
    errno = e ? e : EIO;
    return IH_ERR_IO;
  }
  return IH_OK;
}

ih_status outdir_replace(int dirfd, const char *name, const char *text, const char *shown,
                         ih_error *err) {
  char tmp[400], hex[9];
  ih_status st = IH_ERR_IO;
  for (int attempt = 0; attempt < 8 && st; attempt++) {
    outdir_random_hex(hex, 8);
    snprintf(tmp, sizeof tmp, ".%.255s.tmp-%ld-%s", name, (long)getpid(), hex);
    st = outdir_write_new(dirfd, tmp, text, shown, err);
    if (st && errno != EEXIST) return st;
  }
  if (st) return st;
  if (renameat(dirfd, tmp, dirfd, name)) {
    int e = errno;
    unlinkat(dirfd, tmp, 0);
    return ih_fail(err, IH_ERR_IO, "%s: %s", shown, strerror(e));
  }
  return IH_OK;
}

int outdir_remove_tree(int dirfd, const char *name) {
  int fd = openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? 0 : -1;
  DIR *d = fdopendir(fd);
  if (!d) {
    close(fd);
    return -1;
  }
  struct dirent *e;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) unlinkat(fd, e->d_name, 0);
  closedir(d);
  return unlinkat(dirfd, name, AT_REMOVEDIR);
}
