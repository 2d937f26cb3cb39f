/* tests/unit/test_merge_join.c: the merge's line joining (src/cluster/merge_join.c) on
 * closed-form geometry: a regular 64-gon (radius 50 m) around the common corner of four
 * 100 m unit cores, cut into its four quarters at the core edges, one quarter reversed and
 * one end moved 0.4 mm, joins into one closed ring of 65 vertices whose length is the
 * 64-gon's perimeter 64 * 2r sin(pi/64); a line through two units joins; lines that touch
 * inside a unit, differ in level, or miss each other by 2 mm do not; cliff pieces join end
 * to start only, whatever their heights, and keep their direction; so do contour pieces
 * with a declared direction (higher = 1, contour.h "higher": "right"), at their level, and
 * not with an undeclared piece. */
#include "check.h"
#include "cluster/merge_internal.h"

#define PI 3.14159265358979323846

static double length(const ih__mjoined *j) {
  double s = 0;
  for (size_t i = 0; i + 1 < j->n; i++)
    s += hypot(j->xy[2 * i + 2] - j->xy[2 * i], j->xy[2 * i + 3] - j->xy[2 * i + 1]);
  return s;
}

int main(void) {
  const double cores[4][4] = {{0, 0, 100, 100}, {100, 0, 200, 100}, {0, 100, 100, 200}, {100, 100, 200, 200}};
  /* quarter q spans vertices 16q..16q+16 of the 64-gon; its unit by quadrant */
  const size_t unit_of[4] = {3, 2, 0, 1};
  double xy[4][34];
  ih__mline in[8];
  size_t n = 0;
  for (int q = 0; q < 4; q++) {
    for (int k = 0; k <= 16; k++) {
      double a = (16 * q + k) * 2 * PI / 64;
      xy[q][2 * k] = 100 + 50 * cos(a);
      xy[q][2 * k + 1] = 100 + 50 * sin(a);
    }
    in[n] = (ih__mline){"101", 330, unit_of[q], 17, xy[q], 0};
    n++;
  }
  xy[1][1] += 0.0004; /* the second quarter's start, 0.4 mm off its neighbour's end */
  for (int k = 0; k < 8; k++) { /* the third quarter drawn the other way */
    double tx = xy[2][2 * k], ty = xy[2][2 * k + 1];
    xy[2][2 * k] = xy[2][2 * (16 - k)], xy[2][2 * k + 1] = xy[2][2 * (16 - k) + 1];
    xy[2][2 * (16 - k)] = tx, xy[2][2 * (16 - k) + 1] = ty;
  }
  /* a line y = 30 from x 20 to 180, cut at x = 100 (units 0 and 1) */
  double l0[4] = {20, 30, 100, 30}, l1[4] = {100, 30, 180, 30};
  in[n++] = (ih__mline){"101", 331, 0, 2, l0, 0};
  in[n++] = (ih__mline){"101", 331, 1, 2, l1, 0};
  /* the same level touching l0 inside unit 0 (not on an edge): stays apart; and one on the
   * edge x = 100 at y = 60, 2 mm from another there, and one of another level */
  double t0[4] = {20, 30, 20, 80}, e0[4] = {50, 60, 100, 60}, e1[4] = {100.002, 60, 150, 60},
         d1[4] = {100, 80, 150, 80}, d0[4] = {50, 80, 100, 80};
  in[n++] = (ih__mline){"101", 331, 0, 2, t0, 0};
  ih__mline more[4] = {{"101", 332, 0, 2, e0, 0}, {"101", 332, 1, 2, e1, 0}, {"101", 333, 0, 2, d0, 0}, {"101", 334, 1, 2, d1, 0}};
  ih__mline all[16];
  memcpy(all, in, n * sizeof *in);
  memcpy(all + n, more, sizeof more);
  size_t nall = n + 4;

  ih__mjoined *out = NULL;
  size_t nout = 0;
  ih__mjoin_stats st;
  ih_error err = {0};
  CHECK(ih__merge_join(all, nall, cores, 0.001, &out, &nout, &st, &err) == IH_OK);
  /* ring (1) + joined line (1) + t0 + e0 + e1 + d0 + d1 */
  CHECK_MSG(nout == 7, "%zu lines", nout);
  CHECK_MSG(st.joins == 5, "%zu joins", st.joins); /* 4 in the ring, 1 in the line */
  CHECK(st.closed == 1);
  size_t rings = 0, lines331 = 0;
  for (size_t k = 0; k < nout; k++) {
    if (out[k].closed) {
      rings++;
      CHECK_MSG(out[k].n == 65, "ring of %zu vertices", out[k].n);
      CHECK(out[k].xy[0] == out[k].xy[2 * (out[k].n - 1)] && out[k].xy[1] == out[k].xy[2 * out[k].n - 1]);
      CHECK_NEAR(length(&out[k]), 64 * 100 * sin(PI / 64), 2e-3);
      CHECK(!strcmp(out[k].code, "101") && out[k].level == 330);
    }
    if (out[k].level == 331 && out[k].n == 3) {
      lines331++;
      CHECK_NEAR(length(&out[k]), 160, 1e-12);
    }
  }
  CHECK(rings == 1);
  CHECK(lines331 == 1);
  ih__mjoined_free(out, nout);

  CHECK(ih__on_core_edge(cores[0], 100, 50, 1e-3));
  CHECK(!ih__on_core_edge(cores[0], 50, 50, 1e-3));
  CHECK(ih__on_core_edge(cores[0], 100.0009, 100.0009, 1e-3));
  CHECK(!ih__on_core_edge(cores[0], 100, 100.01, 1e-3));
  CHECK(ih__merge_join(all, nall, cores, 0, &out, &nout, &st, &err) == IH_ERR_ARG);

  /* cliffs (downhill on the right): the pieces of y = 10 from x 20 to 180 through units 0
   * and 1, listed east piece first and measured at other heights, join into one line that
   * still runs west to east; two pieces that meet start to start on x = 100 (their ticks
   * on opposite sides) stay apart */
  double c0[4] = {20, 10, 100, 10}, c1[4] = {100, 10, 180, 10}, s0[4] = {100, 20, 50, 20}, s1[4] = {100, 20, 150, 20};
  ih__mline cl[4] = {{"201", 2.5, 1, 2, c1, 0}, {"201", 2.9, 0, 2, c0, 0}, {"202", 1.5, 0, 2, s0, 0}, {"202", 1.5, 1, 2, s1, 0}};
  CHECK(ih__merge_join(cl, 4, cores, 0.001, &out, &nout, &st, &err) == IH_OK);
  CHECK_MSG(nout == 3, "%zu cliff lines", nout);
  CHECK_MSG(st.joins == 1, "%zu cliff joins", st.joins);
  for (size_t k = 0; k < nout; k++)
    if (!strcmp(out[k].code, "201")) {
      CHECK_MSG(out[k].n == 3, "%zu vertices", out[k].n);
      CHECK(out[k].xy[0] == 20 && out[k].xy[2 * out[k].n - 2] == 180); /* west to east */
    }
  ih__mjoined_free(out, nout);

  /* declared contours: y = 40 from x 20 to 180 in three pieces through units 0, 1 and back
   * (listed last piece first), joined west to east and declared; at y = 50 two pieces that
   * meet start to start (one of them backwards) stay apart, as do a declared and an
   * undeclared piece meeting end to start at y = 70 */
  double h0[4] = {20, 40, 100, 40}, h1[4] = {100, 40, 180, 40}, b0[4] = {100, 50, 40, 50}, b1[4] = {100, 50, 160, 50},
         u0[4] = {30, 70, 100, 70}, u1[4] = {100, 70, 170, 70};
  ih__mline hl[6] = {{"101", 335, 1, 2, h1, 1}, {"101", 335, 0, 2, h0, 1}, {"101", 336, 0, 2, b0, 1},
                     {"101", 336, 1, 2, b1, 1}, {"102", 337, 0, 2, u0, 1}, {"102", 337, 1, 2, u1, 0}};
  CHECK(ih__merge_join(hl, 6, cores, 0.001, &out, &nout, &st, &err) == IH_OK);
  CHECK_MSG(nout == 5, "%zu declared lines", nout);
  CHECK_MSG(st.joins == 1, "%zu declared joins", st.joins);
  size_t declared = 0;
  for (size_t k = 0; k < nout; k++) {
    declared += out[k].higher;
    if (out[k].level == 335) {
      CHECK_MSG(out[k].n == 3 && out[k].higher == 1, "%zu vertices, higher %d", out[k].n, out[k].higher);
      CHECK(out[k].xy[0] == 20 && out[k].xy[2 * out[k].n - 2] == 180); /* west to east */
    }
  }
  CHECK_MSG(declared == 4, "%zu declared", declared);
  ih__mjoined_free(out, nout);
  for (size_t k = 2; k < 4; k++) hl[k].higher = 0; /* undeclared: they join, one reversed */
  CHECK(ih__merge_join(hl, 6, cores, 0.001, &out, &nout, &st, &err) == IH_OK);
  CHECK_MSG(nout == 4 && st.joins == 2, "%zu lines, %zu joins", nout, st.joins);
  ih__mjoined_free(out, nout);
  return check_summary();
}
