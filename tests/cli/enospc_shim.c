/* tests/cli/enospc_shim.c: an LD_PRELOAD library for test_atomic_outputs.sh that makes the
 * disk look full for some files: fwrite and write to a file whose path contains
 * IH_ENOSPC_MATCH fail with ENOSPC (a full disk for that output alone, without a mount).
 * fwrite also sets the stream's error flag (glibc's FILE layout), so that ferror sees it. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int is_target(int fd) {
  const char *match = getenv("IH_ENOSPC_MATCH");
  if (!match || !*match || fd < 0) return 0;
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return strstr(path, match) != NULL;
}

size_t fwrite(const void *p, size_t size, size_t n, FILE *f) {
  static size_t (*real)(const void *, size_t, size_t, FILE *);
  if (!real) real = (size_t (*)(const void *, size_t, size_t, FILE *))dlsym(RTLD_NEXT, "fwrite");
  if (size && n && is_target(fileno(f))) {
    errno = ENOSPC;
    f->_flags |= 0x20; /* glibc's _IO_ERR_SEEN: ferror(f) is true, as after a failed write */
    return 0;
  }
  return real(p, size, n, f);
}

ssize_t write(int fd, const void *p, size_t n) {
  static ssize_t (*real)(int, const void *, size_t);
  if (!real) real = (ssize_t (*)(int, const void *, size_t))dlsym(RTLD_NEXT, "write");
  if (n && is_target(fd)) {
    errno = ENOSPC;
    return -1;
  }
  return real(fd, p, n);
}
