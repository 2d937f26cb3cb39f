/* tests/lidar/truncate_shim.c: an LD_PRELOAD library for test_truncated_cli.sh that
 * truncates a file while a program reads it, at a fixed point rather than after a race.
 * IH_TRUNCATE_PATH names the file, IH_TRUNCATE_AT the size it is cut to. The first
 * pread of that file at or past IH_TRUNCATE_AT cuts it before reading (a reader using
 * pread then finds its data gone), and so does the first madvise(MADV_SEQUENTIAL) (a
 * reader that maps the file calls it right after mmap, then faults on the lost pages). */
/* pread and pread64 are both defined here: not one renamed to the other */
#undef _FILE_OFFSET_BITS
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

static int done;

static void cut(void) {
  const char *path = getenv("IH_TRUNCATE_PATH"), *at = getenv("IH_TRUNCATE_AT");
  if (done || !path || !at) return;
  done = 1;
  if (truncate(path, (off_t)strtoll(at, NULL, 10)) != 0) abort();
}

static int is_target(int fd, off_t offset) {
  const char *path = getenv("IH_TRUNCATE_PATH"), *at = getenv("IH_TRUNCATE_AT");
  struct stat a, b;
  return !done && path && at && offset >= (off_t)strtoll(at, NULL, 10) && fstat(fd, &a) == 0 &&
         stat(path, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

typedef ssize_t (*pread_fn)(int, void *, size_t, off_t);

ssize_t pread(int fd, void *buf, size_t n, off_t offset) {
  static pread_fn real;
  if (!real) real = (pread_fn)dlsym(RTLD_NEXT, "pread");
  if (is_target(fd, offset)) cut();
  return real(fd, buf, n, offset);
}

ssize_t pread64(int fd, void *buf, size_t n, off_t offset) {
  static pread_fn real;
  if (!real) real = (pread_fn)dlsym(RTLD_NEXT, "pread64");
  if (is_target(fd, offset)) cut();
  return real(fd, buf, n, offset);
}

typedef int (*madvise_fn)(void *, size_t, int);

int madvise(void *addr, size_t n, int advice) {
  static madvise_fn real;
  if (!real) real = (madvise_fn)dlsym(RTLD_NEXT, "madvise");
  if (advice == MADV_SEQUENTIAL) cut();
  return real(addr, n, advice);
}
