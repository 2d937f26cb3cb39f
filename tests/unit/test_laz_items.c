/* tests/unit/test_laz_items.c: every LAZ item decompressor (src/lidar/laz/laz_items.h), the
 * chunk table (laz_chunks.c) and the decoder (laz_decoder.c) on real files, against
 * their uncompressed twins in ../shared/data/lidar/ (written by the same tools from
 * the same points):
 *   pdal_autzen_trim.laz  vs .las   POINT10 v2 + GPSTIME11 v2 + RGB12 v2, format 3, laz-perf
 *   lidR_Topography.laz   vs lasR_Topography.las   POINT10 v2 + GPSTIME11 v2, format 1, LASzip
 *   lazrs_point-version-1-point-wise.laz vs .las   POINT10 v1, compressor 1 (point-wise)
 * Items are driven one by one here (not through the decoder), and each item's bytes
 * are compared with the twin's, so a failure names the item. Then the whole reader
 * (chunk table, decoder, parallel windows, 1 and 2 threads) must hand out records equal
 * to the twin's, byte for byte.
 */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/las.h"
#include "lidar/las_internal.h"
#include "lidar/laz/laz.h"
#include "lidar/laz/laz_items.h"

typedef struct item_state {
  int type, version;
  size_t offset, size;
  union {
    ih_laz_point10 p10;
    ih_laz_gpstime11 gps;
    ih_laz_rgb12 rgb;
    ih_laz_byte byte;
  } u;
  uint64_t mismatches;
} item_state;

static int item_init(item_state *s, const ih_laz_item *it) {
  s->type = it->type;
  s->version = it->version;
  s->size = it->size;
  switch (it->type) {
    case IH_LAZ_ITEM_POINT10: return ih__laz_point10_init(&s->u.p10, it->version);
    case IH_LAZ_ITEM_GPSTIME11: return ih__laz_gpstime11_init(&s->u.gps, it->version);
    case IH_LAZ_ITEM_RGB12: return ih__laz_rgb12_init(&s->u.rgb, it->version);
    case IH_LAZ_ITEM_BYTE: return ih__laz_byte_init(&s->u.byte, it->version, it->size);
    default: return -1;
  }
}

static void item_free(item_state *s) {
  switch (s->type) {
    case IH_LAZ_ITEM_POINT10: ih__laz_point10_free(&s->u.p10); break;
    case IH_LAZ_ITEM_GPSTIME11: ih__laz_gpstime11_free(&s->u.gps); break;
    case IH_LAZ_ITEM_RGB12: ih__laz_rgb12_free(&s->u.rgb); break;
    case IH_LAZ_ITEM_BYTE: ih__laz_byte_free(&s->u.byte); break;
  }
}

static void item_begin(item_state *s, const uint8_t *first) {
  switch (s->type) {
    case IH_LAZ_ITEM_POINT10: ih__laz_point10_begin(&s->u.p10, first); break;
    case IH_LAZ_ITEM_GPSTIME11: ih__laz_gpstime11_begin(&s->u.gps, first); break;
    case IH_LAZ_ITEM_RGB12: ih__laz_rgb12_begin(&s->u.rgb, first); break;
    case IH_LAZ_ITEM_BYTE: ih__laz_byte_begin(&s->u.byte, first); break;
  }
}

static void item_decode(item_state *s, ih_arith_decoder *d, uint8_t *out) {
  int v1 = s->version == 1;
  switch (s->type) {
    case IH_LAZ_ITEM_POINT10:
      (v1 ? ih__laz_point10_v1_decode : ih__laz_point10_v2_decode)(&s->u.p10, d, out);
      break;
    case IH_LAZ_ITEM_GPSTIME11:
      (v1 ? ih__laz_gpstime11_v1_decode : ih__laz_gpstime11_v2_decode)(&s->u.gps, d, out);
      break;
    case IH_LAZ_ITEM_RGB12: (v1 ? ih__laz_rgb12_v1_decode : ih__laz_rgb12_v2_decode)(&s->u.rgb, d, out); break;
    case IH_LAZ_ITEM_BYTE: (v1 ? ih__laz_byte_v1_decode : ih__laz_byte_v2_decode)(&s->u.byte, d, out); break;
  }
}

static const char *type_name(int t) {
  return t == IH_LAZ_ITEM_POINT10 ? "POINT10" : t == IH_LAZ_ITEM_GPSTIME11 ? "GPSTIME11"
         : t == IH_LAZ_ITEM_RGB12 ? "RGB12" : "BYTE";
}

/* The whole reader against the twin's records. */
static void check_reader(const char *laz, const uint8_t *twin_records, uint64_t n, size_t rl,
                         int threads) {
  ih_las_open_options o = {.threads = threads};
  ih_las_reader *r;
  ih_error e = {0};
  CHECK_MSG(ih_las_open(laz, &o, &r, &e) == IH_OK, "%s", e.message);
  if (e.code) return;
  size_t cap = 7777; /* not a divisor of the chunk size: windows and copies straddle */
  uint8_t *buf = malloc(cap * rl);
  uint64_t at = 0, bad = 0;
  for (;;) {
    size_t got;
    ih_status st = ih_las_read_records(r, buf, cap, &got, &e);
    CHECK_MSG(st == IH_OK, "%s", e.message);
    if (st || got == 0) break;
    for (size_t i = 0; i < got && at + i < n; i++)
      if (memcmp(buf + i * rl, twin_records + (at + i) * rl, rl)) bad++;
    at += got;
  }
  CHECK_MSG(at == n, "%s: read %" PRIu64 " records, twin has %" PRIu64, laz, at, n);
  CHECK_MSG(bad == 0, "%s (%d threads): %" PRIu64 " records differ from the twin", laz, threads, bad);
  free(buf);
  ih_las_close(r);
}

static void check_pair(const char *dir, const char *laz_name, const char *las_name,
                       int expect_compressor, int expect_version) {
  char laz[1024], las[1024];
  snprintf(laz, sizeof laz, "%s/data/lidar/%s", dir, laz_name);
  snprintf(las, sizeof las, "%s/data/lidar/%s", dir, las_name);
  ih_las_reader *rz, *rs;
  ih_error e = {0};
  ih_las_open_options o = {.threads = 1};
  if (ih_las_open(laz, &o, &rz, &e)) {
    CHECK_MSG(0, "%s", e.message);
    return;
  }
  if (ih_las_open(las, &o, &rs, &e)) {
    CHECK_MSG(0, "%s", e.message);
    ih_las_close(rz);
    return;
  }
  const ih_las_header *hz = ih_las_get_header(rz), *hs = ih_las_get_header(rs);
  CHECK(hz->compressed && !hs->compressed);
  CHECK(hz->point_count == hs->point_count && hz->record_length == hs->record_length);
  uint64_t zsize, ssize;
  const uint8_t *zf = ih__las_reader_bytes(rz, &zsize), *sf = ih__las_reader_bytes(rs, &ssize);
  const uint8_t *twin = sf + hs->offset_to_point_data;
  size_t rl = hs->record_length;
  uint64_t n = hs->point_count;

  const ih_vlr *vlr = ih_las_find_vlr(hz, "laszip encoded", 22204);
  ih_laz_vlr v;
  CHECK(vlr && ih__laz_vlr_parse(vlr->data, vlr->length, &v, &e) == IH_OK);
  CHECK(v.compressor == expect_compressor);
  CHECK(ih__laz_record_size(&v) == rl);
  ih_laz_chunk *chunks;
  size_t nc;
  CHECK_MSG(ih__laz_chunks_read(zf, zsize, hz, &v, &chunks, &nc, &e) == IH_OK, "%s", e.message);
  if (e.code) goto done;
  /* the chunks tile the point data from its start (after the 8-byte table offset) */
  uint64_t expect_off = hz->offset_to_point_data + (expect_compressor == 1 ? 0 : 8), sum = 0;
  for (size_t c = 0; c < nc; c++) {
    CHECK(chunks[c].offset == expect_off);
    expect_off += chunks[c].bytes;
    sum += chunks[c].points;
    if (expect_compressor == 2 && c + 1 < nc) CHECK(chunks[c].points == v.chunk_size);
  }
  CHECK(sum == n);
  if (expect_compressor == 2) {
    uint64_t table = ih_le64(zf + hz->offset_to_point_data);
    CHECK_MSG(expect_off == table, "chunks end at %" PRIu64 ", table at %" PRIu64, expect_off, table);
    CHECK(nc == (n + v.chunk_size - 1) / v.chunk_size);
  } else {
    CHECK(nc == 1 && expect_off == zsize);
  }

  item_state items[IH_LAZ_MAX_ITEMS];
  memset(items, 0, sizeof items);
  size_t off = 0;
  for (unsigned i = 0; i < v.num_items; i++) {
    CHECK(v.items[i].version == expect_version);
    items[i].offset = off;
    off += v.items[i].size;
    CHECK(item_init(&items[i], &v.items[i]) == 0);
  }
  uint8_t rec[256];
  uint64_t at = 0;
  for (size_t c = 0; c < nc; c++) {
    const uint8_t *data = zf + chunks[c].offset;
    /* the first record of a chunk is stored raw */
    CHECK(memcmp(data, twin + at * rl, rl) == 0);
    for (unsigned i = 0; i < v.num_items; i++) item_begin(&items[i], data + items[i].offset);
    ih_arith_decoder d;
    ih__arith_init(&d, data + rl, (size_t)chunks[c].bytes - rl);
    for (uint64_t p = 1; p < chunks[c].points; p++) {
      const uint8_t *want = twin + (at + p) * rl;
      for (unsigned i = 0; i < v.num_items; i++) {
        item_decode(&items[i], &d, rec + items[i].offset);
        if (memcmp(rec + items[i].offset, want + items[i].offset, items[i].size) &&
            items[i].mismatches++ < 3)
          fprintf(stderr, "%s: chunk %zu point %" PRIu64 ": %s differs\n", laz_name, c, p,
                  type_name(items[i].type));
      }
    }
    CHECK(d.overrun == 0);
    CHECK_MSG((uint64_t)(d.p - data) == chunks[c].bytes, "%s chunk %zu: stream ends at %zu of %" PRIu64,
              laz_name, c, (size_t)(d.p - data), chunks[c].bytes);
    at += chunks[c].points;
  }
  for (unsigned i = 0; i < v.num_items; i++) {
    CHECK_MSG(items[i].mismatches == 0, "%s: %s v%d: %" PRIu64 " of %" PRIu64 " items differ", laz_name,
              type_name(items[i].type), items[i].version, items[i].mismatches, n);
    if (items[i].mismatches == 0)
      printf("%s: %s v%d: all %" PRIu64 " items equal the twin's\n", laz_name, type_name(items[i].type),
             items[i].version, n);
    item_free(&items[i]);
  }
  /* the decoder: a chunk's stream must end exactly at its last byte (as LASzip checks),
   * so one byte more or less is corrupt; too short for the raw point; too many asked */
  if (expect_compressor == 2 && nc > 0 && chunks[0].points > 1) {
    ih_laz_decoder *dec;
    CHECK(ih__laz_decoder_new(&v, 0, &dec, &e) == IH_OK);
    uint8_t *out = malloc((size_t)chunks[0].points * rl);
    const uint8_t *data = zf + chunks[0].offset;
    size_t len = (size_t)chunks[0].bytes;
    CHECK(ih__laz_decoder_begin(dec, data, len, chunks[0].points, &e) == IH_OK);
    CHECK(ih__laz_decoder_decode(dec, out, 1, &e) == IH_OK); /* the raw point */
    CHECK(ih__laz_decoder_decode(dec, out + rl, (size_t)chunks[0].points - 1, &e) == IH_OK);
    CHECK(memcmp(out, twin, (size_t)chunks[0].points * rl) == 0);
    CHECK(ih__laz_decoder_decode(dec, out, 1, &e) == IH_ERR_ARG);
    for (int delta = -1; delta <= 1; delta += 2) {
      CHECK(ih__laz_decoder_begin(dec, data, len + delta, chunks[0].points, &e) == IH_OK);
      ih_status st = ih__laz_decoder_decode(dec, out, (size_t)chunks[0].points, &e);
      CHECK_MSG(st == IH_ERR_FORMAT && strstr(e.message, "corrupt"), "len %+d: %d %s", delta, st, e.message);
    }
    CHECK(ih__laz_decoder_begin(dec, data, rl - 1, 5, &e) == IH_ERR_FORMAT);
    free(out);
    ih__laz_decoder_free(dec);
  }
  free(chunks);
  check_reader(laz, twin, n, rl, 1);
  check_reader(laz, twin, n, rl, 2);
  check_reader(laz, twin, n, rl, 3);
done:
  ih_las_close(rz);
  ih_las_close(rs);
}

/* Items the point-wise decoder refuses, with a message naming them. */
static void check_refused(void) {
  ih_laz_vlr v;
  memset(&v, 0, sizeof v);
  v.compressor = IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED;
  v.num_items = 2;
  v.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT10, 20, 2};
  const struct {
    ih_laz_item it;
    const char *word;
  } cases[] = {{{IH_LAZ_ITEM_WAVEPACKET13, 29, 1}, "WAVEPACKET13"},
               {{IH_LAZ_ITEM_GPSTIME11, 8, 0}, "version 0"},
               {{IH_LAZ_ITEM_POINT14, 30, 3}, "POINT14"}};
  for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
    v.items[1] = cases[i].it;
    ih_laz_decoder *d = (ih_laz_decoder *)1;
    ih_error e = {0};
    CHECK(ih__laz_decoder_new(&v, 0, &d, &e) == IH_ERR_UNSUPPORTED && d == NULL);
    CHECK_MSG(strstr(e.message, cases[i].word) != NULL, "'%s' lacks '%s'", e.message, cases[i].word);
  }
}

int main(void) {
  check_refused();
  const char *dir = check_shared();
  check_pair(dir, "pdal_autzen_trim.laz", "pdal_autzen_trim.las", 2, 2);
  check_pair(dir, "lidR_Topography.laz", "lasR_Topography.las", 2, 2);
  check_pair(dir, "lazrs_point-version-1-point-wise.laz", "lazrs_point-version-1-point-wise.las", 1, 1);
  return check_summary();
}
