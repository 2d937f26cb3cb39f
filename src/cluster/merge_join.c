/* src/cluster/merge_join.c: the line pieces of neighbouring work units joined into whole
 * lines (issue 14 item 5; include/isohyp/merge.h).
 *
 * A unit cuts every line at its core box, so a line that crosses k core edges arrives as
 * k + 1 pieces whose ends meet, pairwise, on the edges. Ends on a core edge are put in a
 * grid of cells of side tol (sorted cell keys, binary search of the 3 x 3 cells around
 * each end); candidate pairs (same code and level, within tol) are taken nearest first,
 * each end at most once; then the pieces are walked into chains, and chains that come
 * back to their first piece are rings. The method is the obvious one (the end-point graph
 * of GEOS's LineMerger restricted to the cut ends, with a tolerance instead of exact
 * equality): written here because the ends of two units' pieces agree only to rounding,
 * and only ends on a core edge may be joined (two contours of the same level that touch
 * inside a unit must stay apart). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cluster/merge_internal.h"

int ih__on_core_edge(const double c[4], double x, double y, double tol) {
  int in_x = x >= c[0] - tol && x <= c[2] + tol, in_y = y >= c[1] - tol && y <= c[3] + tol;
  return (in_y && (fabs(x - c[0]) <= tol || fabs(x - c[2]) <= tol)) ||
         (in_x && (fabs(y - c[1]) <= tol || fabs(y - c[3]) <= tol));
}

typedef struct cut_end {
  int64_t cx, cy;  /* cell */
  size_t end;      /* 2 * piece + (0 start, 1 end) */
  double x, y;
} cut_end;

typedef struct cand {
  double d;
  int same_unit;
  size_t a, b;     /* ends, a < b */
} cand;

static int cmp_end(const void *pa, const void *pb) {
  const cut_end *a = pa, *b = pb;
  if (a->cx != b->cx) return a->cx < b->cx ? -1 : 1;
  if (a->cy != b->cy) return a->cy < b->cy ? -1 : 1;
  return a->end < b->end ? -1 : a->end > b->end;
}

static int cmp_cand(const void *pa, const void *pb) {
  const cand *a = pa, *b = pb;
  if (a->same_unit != b->same_unit) return a->same_unit - b->same_unit;
  if (a->d != b->d) return a->d < b->d ? -1 : 1;
  if (a->a != b->a) return a->a < b->a ? -1 : 1;
  return a->b < b->b ? -1 : a->b > b->b;
}

static void end_xy(const ih__mline *in, size_t e, double *x, double *y) {
  const ih__mline *p = &in[e / 2];
  size_t v = e % 2 ? p->n - 1 : 0;
  *x = p->xy[2 * v];
  *y = p->xy[2 * v + 1];
}

/* Cliffs (201, 202) carry their downhill side on the right: their pieces join end to start
 * only, and their level (the height the unit measured along the line it saw) is not
 * compared. */
static int is_cliff(const ih__mline *a) { return !strcmp(a->code, "201") || !strcmp(a->code, "202"); }

/* Lines whose side matters: cliffs, and contours with a declared direction (higher ground
 * on the right): joined end to start only, chains walked from their first piece's start. */
static int directed(const ih__mline *a) { return is_cliff(a) || a->higher; }

static int same_kind(const ih__mline *a, const ih__mline *b) {
  if (strcmp(a->code, b->code) || a->higher != b->higher) return 0;
  return is_cliff(a) || fabs(a->level - b->level) <= 1e-9 * (1 + fabs(a->level));
}

void ih__mjoined_free(ih__mjoined *j, size_t n) {
  if (!j) return;
  for (size_t k = 0; k < n; k++) free(j[k].xy);
  free(j);
}

/* append piece p's vertices (reversed when rev), skipping the first when skip_first */
static int append(ih__mjoined *o, size_t *cap, const ih__mline *p, int rev, int skip_first) {
  size_t need = o->n + p->n;
  if (need > *cap) {
    size_t nc = *cap ? *cap : 64;
    while (nc < need) nc *= 2;
    double *nx = realloc(o->xy, 2 * nc * sizeof *nx);
    if (!nx) return -1;
    o->xy = nx;
    *cap = nc;
  }
  for (size_t i = skip_first ? 1 : 0; i < p->n; i++) {
    size_t v = rev ? p->n - 1 - i : i;
    o->xy[2 * o->n] = p->xy[2 * v];
    o->xy[2 * o->n + 1] = p->xy[2 * v + 1];
    o->n++;
  }
  return 0;
}

ih_status ih__merge_join(const ih__mline *in, size_t n, const double (*cores)[4], double tol,
                         ih__mjoined **out, size_t *nout, ih__mjoin_stats *stats, ih_error *err) {
  *out = NULL;
  *nout = 0;
  memset(stats, 0, sizeof *stats);
  if (!(tol > 0)) return ih_fail(err, IH_ERR_ARG, "merge: the join tolerance must be > 0");
  ih_status st = IH_OK;
  cut_end *ends = malloc((2 * n + 1) * sizeof *ends);
  size_t *link = malloc((2 * n + 1) * sizeof *link);
  unsigned char *seen = calloc(n + 1, 1);
  cand *cands = NULL;
  size_t ncand = 0, capcand = 0, ne = 0;
  ih__mjoined *res = NULL;
  size_t nres = 0;
  if (!ends || !link || !seen) goto nomem;
  for (size_t e = 0; e < 2 * n; e++) {
    link[e] = SIZE_MAX;
    double x, y;
    end_xy(in, e, &x, &y);
    if (!ih__on_core_edge(cores[in[e / 2].unit], x, y, tol)) continue;
    ends[ne++] = (cut_end){(int64_t)floor(x / tol), (int64_t)floor(y / tol), e, x, y};
  }
  stats->cut_ends = ne;
  qsort(ends, ne, sizeof *ends, cmp_end);
  for (size_t i = 0; i < ne; i++) {
    for (int64_t dx = -1; dx <= 1; dx++)
      for (int64_t dy = -1; dy <= 1; dy++) {
        /* the first end of cell (cx + dx, cy + dy) */
        cut_end key = {ends[i].cx + dx, ends[i].cy + dy, 0, 0, 0};
        size_t lo = 0, hi = ne;
        while (lo < hi) {
          size_t mid = (lo + hi) / 2;
          if (cmp_end(&ends[mid], &key) < 0) lo = mid + 1;
          else hi = mid;
        }
        for (size_t j = lo; j < ne && ends[j].cx == key.cx && ends[j].cy == key.cy; j++) {
          if (ends[j].end <= ends[i].end) continue; /* each pair once */
          const ih__mline *a = &in[ends[i].end / 2], *b = &in[ends[j].end / 2];
          if (!same_kind(a, b)) continue;
          if (directed(a) && ends[i].end % 2 == ends[j].end % 2) continue; /* start to start: the sides would flip */
          double d = hypot(ends[i].x - ends[j].x, ends[i].y - ends[j].y);
          if (d > tol) continue;
          if (ncand == capcand) {
            size_t nc = capcand ? 2 * capcand : 256;
            cand *nb = realloc(cands, nc * sizeof *nb);
            if (!nb) goto nomem;
            cands = nb;
            capcand = nc;
          }
          cands[ncand++] = (cand){d, a->unit == b->unit, ends[i].end, ends[j].end};
        }
      }
  }
  qsort(cands, ncand, sizeof *cands, cmp_cand);
  for (size_t k = 0; k < ncand; k++) {
    if (link[cands[k].a] != SIZE_MAX || link[cands[k].b] != SIZE_MAX) continue;
    link[cands[k].a] = cands[k].b;
    link[cands[k].b] = cands[k].a;
    stats->joins++;
  }
  /* chains: first those with a free end (open lines), then what is left (rings) */
  size_t capres = 0;
  for (int pass = 0; pass < 2; pass++)
    for (size_t p = 0; p < n; p++) {
      if (seen[p]) continue;
      int rev;
      if (pass == 1) rev = 0;
      else if (link[2 * p] == SIZE_MAX) rev = 0;
      else if (link[2 * p + 1] == SIZE_MAX && !directed(&in[p])) rev = 1; /* a directed chain starts at its start */
      else continue;
      if (nres == capres) {
        size_t nc = capres ? 2 * capres : 256;
        ih__mjoined *nb = realloc(res, nc * sizeof *nb);
        if (!nb) goto nomem;
        res = nb;
        capres = nc;
      }
      ih__mjoined *o = &res[nres++];
      memset(o, 0, sizeof *o);
      memcpy(o->code, in[p].code, sizeof o->code);
      o->level = in[p].level;
      o->higher = in[p].higher;
      size_t cap = 0, q = p;
      int first = 1;
      for (;;) {
        seen[q] = 1;
        if (append(o, &cap, &in[q], rev, !first)) goto nomem;
        first = 0;
        size_t exit_end = 2 * q + (rev ? 0 : 1), next = link[exit_end];
        if (next == SIZE_MAX) break;
        q = next / 2;
        rev = next % 2; /* entered at its end: walk it backwards */
        if (seen[q]) { /* back at the start: a ring */
          o->closed = 1;
          o->xy[2 * (o->n - 1)] = o->xy[0];
          o->xy[2 * (o->n - 1) + 1] = o->xy[1];
          stats->closed++;
          break;
        }
      }
      if (o->closed && o->n < 4) { /* a ring of fewer than three distinct vertices: a line */
        o->closed = 0;
        stats->closed--;
      }
    }
  *out = res;
  *nout = nres;
  res = NULL;
  nres = 0;
  goto done;
nomem:
  st = ih_fail(err, IH_ERR_NOMEM, "merge: out of memory joining %zu line pieces", n);
done:
  ih__mjoined_free(res, nres);
  free(ends);
  free(link);
  free(seen);
  free(cands);
  return st;
}
