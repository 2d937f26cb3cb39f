/* tests/unit/test_output_set.c: an output set (src/base/output_set.h) of many files: the
 * temporary path handed out for each stays valid while more are added (the map run adds
 * its template GeoTIFFs first and writes the .omap's temporary after the later adds; a
 * list that moved in memory once gave it a stale path), commit puts every file in place
 * with what was written to its temporary, and abort leaves nothing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/output_set.h"
#include "check.h"

enum { N = 37 };

int main(void) {
  char dir[] = "/tmp/ih_outset_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  ih_error err = {0};
  for (int commit = 1; commit >= 0; commit--) {
    ih__output_set s;
    ih__output_set_init(&s);
    const char *tmp[N];
    char saved[N][4096], final[N][4200];
    for (int k = 0; k < N; k++) {
      snprintf(final[k], sizeof final[k], "%s/f%d-%d.txt", dir, commit, k);
      CHECK(ih__output_set_add(&s, final[k], &tmp[k], &err) == IH_OK);
      snprintf(saved[k], sizeof saved[k], "%s", tmp[k]);
    }
    for (int k = 0; k < N; k++) { /* every pointer still names its own temporary */
      CHECK_MSG(!strcmp(tmp[k], saved[k]), "temporary %d: %s, was %s", k, tmp[k], saved[k]);
      FILE *f = fopen(tmp[k], "w");
      CHECK(f != NULL);
      if (f) {
        fprintf(f, "%d\n", k);
        fclose(f);
      }
    }
    if (commit) {
      CHECK(ih__output_set_commit(&s, &err) == IH_OK);
      for (int k = 0; k < N; k++) {
        FILE *f = fopen(final[k], "r");
        int v = -1;
        CHECK(f && fscanf(f, "%d", &v) == 1 && v == k);
        if (f) fclose(f);
        CHECK(access(saved[k], F_OK) != 0);
        unlink(final[k]);
      }
    } else {
      ih__output_set_abort(&s);
      for (int k = 0; k < N; k++) CHECK(access(saved[k], F_OK) != 0 && access(final[k], F_OK) != 0);
    }
  }
  CHECK(rmdir(dir) == 0); /* nothing left in it */
  return check_summary();
}
