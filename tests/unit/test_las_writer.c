/* tests/unit/test_las_writer.c: the LAS writer, read back through isohyp's own reader
 * (an independent reader is run on its output in tests/lidar/test_demo.sh).
 * For formats 0, 1, 2, 3 and 6: every stored integer equals round((x - offset) /
 * scale) computed here, every attribute comes back, the header's count, points by
 * return and bounds equal what the test counts itself, the CRS record says what the
 * EPSG registry says (SWEREF99 TM: EPSG 3006 in metres, 9001; NAD83 California zone 6
 * (ftUS): 2230 in US survey feet, 9003). Error paths leave no file behind and never
 * touch an existing target before close. */
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <stdint.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/las.h"
#include "isohyp/las_writer.h"

static char dir[256];

/* Files in dir (the test's scratch folder). */
static int count_files(void) {
  DIR *d = opendir(dir);
  int n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
  if (d) closedir(d);
  return n;
}

static uint64_t lcg(uint64_t *s) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return *s >> 33;
}

#define N 5000

static void make_points(ih_point *p, int n, int max_ret, int max_class) {
  uint64_t s = 42;
  for (int i = 0; i < n; i++) {
    memset(&p[i], 0, sizeof p[i]);
    p[i].x = 500000 + (double)lcg(&s) / (1u << 31) * 400.0 + 1e-4 * (double)(lcg(&s) % 1000);
    p[i].y = 6400000 + (double)lcg(&s) / (1u << 31) * 400.0;
    p[i].z = 100 + (double)lcg(&s) / (1u << 31) * 80.0 - 40.0;
    p[i].intensity = (uint16_t)lcg(&s);
    p[i].number_of_returns = (uint8_t)(1 + lcg(&s) % (unsigned)max_ret);
    p[i].return_number = (uint8_t)(1 + lcg(&s) % p[i].number_of_returns);
    p[i].classification = (uint8_t)(lcg(&s) % (unsigned)(max_class + 1));
    p[i].flags = (uint8_t)(lcg(&s) % (max_ret > 7 ? 16 : 8));
    p[i].gps_time = 401000000.0 + (double)lcg(&s) * 1e-3;
  }
}

/* GeoKey value of key id, -1 if absent (location 0 only). */
static int geokey(const ih_las_header *h, int id) {
  const ih_vlr *v = ih_las_find_vlr(h, "LASF_Projection", 34735);
  if (!v || v->length < 8) return -1;
  const uint8_t *d = v->data;
  int n = d[6] | d[7] << 8;
  if ((uint64_t)(8 + 8 * n) > v->length) return -2;
  for (int k = 0; k < n; k++) {
    const uint8_t *e = d + 8 + 8 * k;
    if ((e[0] | e[1] << 8) == id && (e[2] | e[3] << 8) == 0) return e[6] | e[7] << 8;
  }
  return -1;
}

static void round_trip(int format) {
  static ih_point pts[N];
  int max_ret = format == 6 ? 15 : 5, max_class = format == 6 ? 255 : 31;
  make_points(pts, N, max_ret, max_class);
  char path[300];
  snprintf(path, sizeof path, "%s/f%d.las", dir, format);
  ih_las_writer_options o;
  ih_las_writer_options_default(&o);
  CHECK(o.point_format == 1 && o.scale[0] == 0.01);
  o.point_format = format;
  o.scale[0] = 0.01, o.scale[1] = 0.001, o.scale[2] = 0.0025;
  o.offset[0] = 500000, o.offset[1] = 6400000, o.offset[2] = -100;
  o.epsg = 3006;
  o.creation_day = 40, o.creation_year = 2025;
  ih_las_writer *w;
  ih_error err = {0};
  CHECK_MSG(ih_las_writer_open(path, &o, &w, &err) == IH_OK, "%s", err.message);
  if (!w) return;
  /* in batches of uneven size */
  for (int i = 0; i < N;) {
    int k = i % 7 == 0 ? 1 : 777;
    if (i + k > N) k = N - i;
    CHECK_MSG(ih_las_writer_add(w, pts + i, (size_t)k, &err) == IH_OK, "%s", err.message);
    i += k;
  }
  CHECK(ih_las_writer_count(w) == N);
  CHECK(access(path, F_OK) != 0); /* nothing at the target before close */
  CHECK_MSG(ih_las_writer_close(w, &err) == IH_OK, "%s", err.message);

  ih_las_reader *r;
  CHECK_MSG(ih_las_open(path, NULL, &r, &err) == IH_OK, "%s", err.message);
  if (!r) return;
  const ih_las_header *h = ih_las_get_header(r);
  CHECK(h->version_major == 1 && h->version_minor == (format == 6 ? 4 : 2));
  CHECK(h->point_format == format && h->record_length == ih_las_format_size(format));
  CHECK(h->point_count == N);
  CHECK(h->legacy_point_count == (format == 6 ? 0u : (uint32_t)N));
  CHECK(h->creation_day == 40 && h->creation_year == 2025);
  CHECK(h->scale[1] == 0.001 && h->offset[2] == -100);
  uint64_t by_ret[15] = {0};
  double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  double tmn[3] = {INFINITY, INFINITY, INFINITY}, tmx[3] = {-INFINITY, -INFINITY, -INFINITY};
  uint8_t *buf = malloc((size_t)N * h->record_length);
  size_t got, total = 0;
  int bad_int = 0, bad_attr = 0;
  while (ih_las_read_records(r, buf, N, &got, &err) == IH_OK && got) {
    for (size_t i = 0; i < got; i++, total++) {
      ih_point q;
      ih_las_point_decode(h, buf + i * h->record_length, &q);
      const ih_point *p = &pts[total];
      const double in[3] = {p->x, p->y, p->z};
      const int32_t got_i[3] = {q.X, q.Y, q.Z};
      const double out[3] = {q.x, q.y, q.z};
      for (int k = 0; k < 3; k++) {
        double want = nearbyint((in[k] - o.offset[k]) / o.scale[k]);
        if ((double)got_i[k] != want || fabs(out[k] - in[k]) > o.scale[k] * 0.5 + 1e-9) bad_int++;
        if (out[k] < mn[k]) mn[k] = out[k];
        if (out[k] > mx[k]) mx[k] = out[k];
        if (in[k] < tmn[k]) tmn[k] = in[k];
        if (in[k] > tmx[k]) tmx[k] = in[k];
      }
      double gps = (format == 1 || format == 3 || format == 6) ? p->gps_time : 0.0;
      int flag_mask = format == 6 ? 15 : 7;
      if (q.intensity != p->intensity || q.return_number != p->return_number ||
          q.number_of_returns != p->number_of_returns || q.classification != p->classification ||
          q.flags != (p->flags & flag_mask) || q.gps_time != gps)
        bad_attr++;
      by_ret[p->return_number - 1]++;
    }
  }
  CHECK(total == N);
  CHECK_MSG(bad_int == 0, "format %d: %d coordinates differ", format, bad_int);
  CHECK_MSG(bad_attr == 0, "format %d: %d attribute sets differ", format, bad_attr);
  for (int k = 0; k < (format == 6 ? 15 : 5); k++) CHECK(h->points_by_return[k] == by_ret[k]);
  for (int k = 0; k < 3; k++) {
    CHECK(h->min[k] == mn[k] && h->max[k] == mx[k]);
    CHECK_NEAR(h->min[k], tmn[k], o.scale[k] * 0.5 + 1e-9);
    CHECK_NEAR(h->max[k], tmx[k], o.scale[k] * 0.5 + 1e-9);
  }
  ih_las_stats *st = malloc(sizeof *st);
  CHECK(ih_las_scan(r, st, &err) == IH_OK);
  for (int k = 0; k < 3; k++) CHECK(st->min[k] == h->min[k] && st->max[k] == h->max[k]);
  free(st);
  if (format == 6) {
    const ih_vlr *v = ih_las_find_vlr(h, "LASF_Projection", 2112);
    CHECK(v != NULL && (h->global_encoding & 16));
    CHECK(v && memchr(v->data, 0, v->length) && strstr((const char *)v->data, "SWEREF99 TM"));
    CHECK(ih_las_find_vlr(h, "LASF_Projection", 34735) == NULL);
  } else {
    CHECK(geokey(h, 1024) == 1);    /* projected */
    CHECK(geokey(h, 3072) == 3006); /* ProjectedCSType */
    CHECK(geokey(h, 3076) == 9001); /* metre */
    CHECK(geokey(h, 4096) == -1);   /* no vertical CRS asked for */
  }
  free(buf);
  ih_las_close(r);
  unlink(path);
}

static void test_raw_and_units(void) {
  char path[300];
  snprintf(path, sizeof path, "%s/raw.las", dir);
  ih_point p[3] = {{0}};
  p[0].X = -2147483647 - 1, p[1].X = 2147483647, p[2].X = 17;
  p[0].Y = 5, p[1].Y = -5, p[2].Y = 0;
  p[0].Z = 1, p[1].Z = 2, p[2].Z = 3;
  for (int i = 0; i < 3; i++) p[i].return_number = p[i].number_of_returns = 1;
  ih_las_writer_options o;
  ih_las_writer_options_default(&o);
  o.raw_xyz = 1;
  o.point_format = 0;
  o.epsg = 2230; /* NAD83 / California zone 6 (ftUS) */
  o.vertical_epsg = 5703; /* NAVD88 height (metres) */
  ih_las_writer *w;
  ih_error err = {0};
  CHECK_MSG(ih_las_writer_open(path, &o, &w, &err) == IH_OK, "%s", err.message);
  if (!w) return;
  CHECK(ih_las_writer_add(w, p, 3, &err) == IH_OK);
  CHECK(ih_las_writer_close(w, &err) == IH_OK);
  ih_las_reader *r;
  CHECK_MSG(ih_las_open(path, NULL, &r, &err) == IH_OK, "%s", err.message);
  if (!r) return;
  const ih_las_header *h = ih_las_get_header(r);
  uint8_t buf[3 * 20];
  size_t got;
  CHECK(ih_las_read_records(r, buf, 3, &got, &err) == IH_OK && got == 3);
  for (int i = 0; i < 3; i++) {
    ih_point q;
    ih_las_point_decode(h, buf + 20 * i, &q);
    CHECK(q.X == p[i].X && q.Y == p[i].Y && q.Z == p[i].Z);
  }
  CHECK_NEAR(h->min[0], -2147483648.0 * 0.01, 1e-6);
  CHECK_NEAR(h->max[0], 2147483647.0 * 0.01, 1e-6);
  CHECK(geokey(h, 3072) == 2230);
  CHECK(geokey(h, 3076) == 9003); /* US survey foot */
  CHECK(geokey(h, 4096) == 5703);
  CHECK(geokey(h, 4099) == 9001);
  ih_las_close(r);
  unlink(path);
}

static void test_empty(void) {
  char path[300];
  snprintf(path, sizeof path, "%s/empty.las", dir);
  ih_las_writer *w;
  ih_error err = {0};
  CHECK(ih_las_writer_open(path, NULL, &w, &err) == IH_OK);
  CHECK(w && ih_las_writer_close(w, &err) == IH_OK);
  ih_las_reader *r;
  CHECK(ih_las_open(path, NULL, &r, &err) == IH_OK);
  if (r) {
    CHECK(ih_las_get_header(r)->point_count == 0);
    CHECK(ih_las_get_header(r)->point_format == 1);
    CHECK(ih_las_get_header(r)->vlr_count == 0);
    ih_las_close(r);
  }
  unlink(path);
}

static void test_errors(void) {
  char path[300];
  ih_error err = {0};
  ih_las_writer *w = NULL;
  ih_las_writer_options o;
  ih_las_writer_options_default(&o);

  snprintf(path, sizeof path, "%s/no/such/folder/x.las", dir);
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_ERR_IO && w == NULL);
  CHECK(strstr(err.message, "x.las") != NULL);

  snprintf(path, sizeof path, "%s/bad.las", dir);
  o.point_format = 4;
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_ERR_ARG);
  o.point_format = 1;
  o.scale[2] = 0;
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_ERR_ARG);
  o.scale[2] = 0.01;
  o.epsg = 4326; /* geographic, not projected */
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_ERR_CRS);
  o.epsg = 3006;
  o.vertical_epsg = 3006; /* not vertical */
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_ERR_CRS);
  o.vertical_epsg = 0;
  CHECK(count_files() == 0);

  /* An existing target is untouched until close, and after an abort. */
  FILE *f = fopen(path, "w");
  fputs("old", f);
  fclose(f);
  ih_point p = {0};
  p.x = 500000, p.y = 6400000, p.z = 100, p.return_number = p.number_of_returns = 1;
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &p, 1, &err) == IH_OK);
  CHECK(count_files() == 2); /* target + temporary */
  ih_las_writer_abort(w);
  CHECK(count_files() == 1);
  char back[8] = {0};
  f = fopen(path, "r");
  CHECK(f && fread(back, 1, 7, f) == 3 && !strcmp(back, "old"));
  if (f) fclose(f);

  /* Unstorable points: rejected, and a failed writer leaves nothing on close. */
  ih_point bad = p;
  bad.classification = 32;
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &bad, 1, &err) == IH_ERR_ARG);
  CHECK(ih_las_writer_add(w, &p, 1, &err) != IH_OK);
  CHECK(ih_las_writer_close(w, &err) != IH_OK);
  CHECK(count_files() == 1);
  bad = p;
  bad.return_number = 8;
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &bad, 1, &err) == IH_ERR_ARG);
  ih_las_writer_abort(w);
  bad = p;
  bad.x = 500000 + 0.01 * 3e9; /* beyond int32 at scale 0.01 */
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &bad, 1, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "point 1") != NULL);
  ih_las_writer_abort(w);
  CHECK(count_files() == 1);

  /* Close replaces the target. */
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &p, 1, &err) == IH_OK);
  CHECK(ih_las_writer_close(w, &err) == IH_OK);
  CHECK(count_files() == 1);
  ih_las_reader *r;
  CHECK(ih_las_open(path, NULL, &r, &err) == IH_OK);
  if (r) {
    CHECK(ih_las_get_header(r)->point_count == 1);
    ih_las_close(r);
  }
  unlink(path);

  /* Rename onto a folder fails at close: nothing left but the folder. */
  snprintf(path, sizeof path, "%s/adir", dir);
  CHECK(mkdir(path, 0777) == 0);
  CHECK(ih_las_writer_open(path, &o, &w, &err) == IH_OK);
  CHECK(ih_las_writer_add(w, &p, 1, &err) == IH_OK);
  CHECK(ih_las_writer_close(w, &err) == IH_ERR_IO);
  CHECK(count_files() == 1);
  rmdir(path);
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/ih_test_las_writer.XXXXXX");
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  int formats[] = {0, 1, 2, 3, 6};
  for (int i = 0; i < 5; i++) round_trip(formats[i]);
  test_raw_and_units();
  test_empty();
  test_errors();
  CHECK(count_files() == 0);
  rmdir(dir);
  return check_summary();
}
