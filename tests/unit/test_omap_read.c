/* tests/unit/test_omap_read.c: the contour reader's .omap path (ih_contours_read in
 * src/contour/contour_read.c) on hostile XML, written here to temporary files:
 *   - a plain map (georeferencing, symbol 101, one object of two vertices 20 m apart on a
 *     64 x 64 DEM) gives one line: the control;
 *   - the same map with a DTD whose entity b refers to entity a (the 120-byte probe of
 *     issue 12, which used to overflow the stack in a recursive walk into the entity
 *     references), with &b; inside the coordinates: entities are not expanded, so the
 *     reference adds nothing and the same one line comes back;
 *   - that probe alone (no georeferencing): a clean IH_ERR_FORMAT;
 *   - "billion laughs" (ten entities of ten references each) in the coordinates and in an
 *     attribute: refused by the parser or read without expansion, within a second;
 *   - 100 000 nested elements: libxml2's depth limit refuses it (no XML_PARSE_HUGE),
 *     and nothing recurses;
 *   - an external entity (SYSTEM "file:///etc/passwd"): not loaded, the line still read;
 *   - zero lines: a map with the contour symbol and no object reads as an empty set. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/contour.h"
#include "isohyp/score.h"

static char dir[] = "/tmp/ih_omap_read_XXXXXX";

#define HEAD "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
#define MAP_OPEN                                                                       \
  "<map version=\"9\"><georeferencing scale=\"1000\" grid_scale_factor=\"1\" grivation=\"0\">" \
  "<projected_crs id=\"Local\"><ref_point x=\"32\" y=\"32\"/></projected_crs>"           \
  "</georeferencing><symbols count=\"1\"><symbol type=\"2\" id=\"0\" code=\"101\"/></symbols>"
#define OBJECT(coords)                                                                  \
  "<parts count=\"1\"><part name=\"default\"><objects count=\"1\"><object type=\"1\" "   \
  "symbol=\"0\"><coords count=\"2\">" coords "</coords></object></objects></part></parts>"

static ih_status read_text(const char *name, const char *text, const ih_raster *dem,
                           size_t *lines, double *seconds, ih_error *err) {
  char path[256];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "wb");
  if (!f || fputs(text, f) < 0 || fclose(f)) abort();
  ih_contour_set set;
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  ih_status st = ih_contours_read(path, dem, 1.0, 0.0, &set, NULL, err);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  *seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
  *lines = st ? 0 : set.count;
  if (!st) ih_contour_set_free(&set);
  unlink(path);
  return st;
}

int main(void) {
  if (!mkdtemp(dir)) return 1;
  enum { N = 64 };
  static float z[N * N];
  for (int j = 0; j < N; j++)
    for (int i = 0; i < N; i++) z[j * N + i] = (float)i + 0.3f * (float)j;
  ih_raster dem = {N, N, 0, N, 1, 1, z, 0, 0, NULL};
  ih_error err = {0};
  size_t lines;
  double sec;

  ih_status st = read_text("plain.omap", HEAD MAP_OPEN OBJECT("-10000 0;10000 0;") "</map>",
                           &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_OK && lines == 1, "plain: %d %s, %zu lines", st, err.message, lines);

  st = read_text("entity.omap",
                 HEAD "<!DOCTYPE map [<!ENTITY a \"x\"><!ENTITY b \"&a;\">]>" MAP_OPEN
                      OBJECT("-10000 0;&b;10000 0;") "</map>",
                 &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_OK && lines == 1, "entity: %d %s, %zu lines", st, err.message, lines);

  st = read_text("probe.omap",
                 "<?xml version=\"1.0\"?><!DOCTYPE map [<!ENTITY a \"x\"><!ENTITY b \"&a;\">]>"
                 "<map>&b;</map>",
                 &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_ERR_FORMAT, "probe: %d %s", st, err.message);

  char laughs[4096] = HEAD "<!DOCTYPE map [<!ENTITY l0 \"ha\">";
  for (int k = 1; k < 10; k++) {
    char e[256];
    int n = snprintf(e, sizeof e, "<!ENTITY l%d \"", k);
    for (int r = 0; r < 10; r++) n += snprintf(e + n, sizeof e - (size_t)n, "&l%d;", k - 1);
    snprintf(e + n, sizeof e - (size_t)n, "\">");
    strcat(laughs, e);
  }
  strcat(laughs, "]>" MAP_OPEN OBJECT("-10000 0;&l9;10000 0;") "<x a=\"&l9;\"/></map>");
  st = read_text("laughs.omap", laughs, &dem, &lines, &sec, &err);
  CHECK_MSG((st == IH_ERR_FORMAT || (st == IH_OK && lines == 1)) && sec < 1.0,
            "billion laughs: %d %s, %zu lines, %.2f s", st, err.message, lines, sec);

  enum { DEPTH = 100000 };
  char *deep = malloc(DEPTH * 7 + 4096);
  if (!deep) abort();
  char *p = deep + sprintf(deep, HEAD "<map>");
  for (int k = 0; k < DEPTH; k++) p += sprintf(p, "<g>");
  for (int k = 0; k < DEPTH; k++) p += sprintf(p, "</g>");
  sprintf(p, "</map>");
  st = read_text("deep.omap", deep, &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_ERR_FORMAT, "deep: %d %s", st, err.message);
  free(deep);

  st = read_text("external.omap",
                 HEAD "<!DOCTYPE map [<!ENTITY e SYSTEM \"file:///etc/passwd\">]>" MAP_OPEN
                      OBJECT("-10000 0;&e;10000 0;") "</map>",
                 &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_OK && lines == 1, "external entity: %d %s, %zu lines", st, err.message,
            lines);

  st = read_text("empty.omap",
                 HEAD MAP_OPEN "<parts count=\"1\"><part name=\"default\"><objects count=\"0\"/>"
                               "</part></parts></map>",
                 &dem, &lines, &sec, &err);
  CHECK_MSG(st == IH_OK && lines == 0, "no objects: %d %s, %zu lines", st, err.message, lines);
  rmdir(dir);
  return check_summary();
}
