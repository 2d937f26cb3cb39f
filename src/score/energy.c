/* src/score/energy.c: the contour energy F (thesis eq. 2.12, §3.4.1): the bending energy
 * ∫κ² ds of a line divided by its length, the curvature taken at the vertices as the
 * turning angle over the mean length of the two adjacent segments:
 *     κ_i = θ_i / m_i,  ∫κ² ds ≈ Σ κ_i² m_i = Σ θ_i² / m_i,  F = Σ θ_i² / m_i / L.
 * θ_i = atan2(|a × b|, a · b) for the incoming and outgoing segment vectors a, b (0..π).
 * Open lines: interior vertices only; rings: every vertex (the repeated closing vertex
 * once). Zero-length segments are dropped first. For a circle of radius r sampled at n
 * equally spaced points, θ = 2π/n, m = L/n = 2r sin(π/n): F = (π/n)² / (r sin(π/n))²,
 * which tends to 1/r² with relative error (π/n)²/3 + O(n^-4) (test_score_energy.c).
 * The score's energy leaves out the dots (rings of at most knoll_area, score.h "Dots"). */
#include <math.h>
#include <stdlib.h>

#include "isohyp/score.h"

double ih_polyline_energy(const ih_polyline *line) {
  if (!line || line->n < 2) return 0;
  const double *xy = line->xy;
  size_t n = line->closed && line->n > 1 ? line->n - 1 : line->n;
  int closed = line->closed != 0;
  /* distinct consecutive vertices: indices into xy, built on the fly */
  size_t m = 0;
  size_t stack_idx[256];
  size_t *idx = n <= 256 ? stack_idx : malloc(n * sizeof *idx);
  if (!idx) return NAN;
  for (size_t k = 0; k < n; k++) {
    if (m && xy[2 * k] == xy[2 * idx[m - 1]] && xy[2 * k + 1] == xy[2 * idx[m - 1] + 1]) continue;
    idx[m++] = k;
  }
  if (closed && m > 1 && xy[2 * idx[m - 1]] == xy[2 * idx[0]] &&
      xy[2 * idx[m - 1] + 1] == xy[2 * idx[0] + 1])
    m--;
  double F = 0;
  if (m >= 3) {
    double L = 0, E = 0;
    size_t nseg = closed ? m : m - 1;
    for (size_t s = 0; s < nseg; s++) {
      size_t a = idx[s], b = idx[(s + 1) % m];
      L += hypot(xy[2 * b] - xy[2 * a], xy[2 * b + 1] - xy[2 * a + 1]);
    }
    size_t first = closed ? 0 : 1, last = closed ? m : m - 1;
    for (size_t v = first; v < last; v++) {
      size_t a = idx[(v + m - 1) % m], b = idx[v], c = idx[(v + 1) % m];
      double ax = xy[2 * b] - xy[2 * a], ay = xy[2 * b + 1] - xy[2 * a + 1];
      double bx = xy[2 * c] - xy[2 * b], by = xy[2 * c + 1] - xy[2 * b + 1];
      double la = hypot(ax, ay), lb = hypot(bx, by);
      double th = atan2(fabs(ax * by - ay * bx), ax * bx + ay * by);
      E += th * th / (0.5 * (la + lb));
    }
    F = L > 0 ? E / L : 0;
  }
  if (idx != stack_idx) free(idx);
  return F;
}

double ih_polyline_length(const ih_polyline *line) {
  double L = 0;
  for (size_t k = 0; line && k + 1 < line->n; k++)
    L += hypot(line->xy[2 * k + 2] - line->xy[2 * k], line->xy[2 * k + 3] - line->xy[2 * k + 1]);
  return L;
}

double ih_contour_set_energy(const ih_contour_set *set) {
  double s = 0;
  for (size_t i = 0; set && i < set->count; i++) s += ih_polyline_energy(&set->lines[i]);
  return s;
}

double ih_polyline_area(const ih_polyline *line) {
  if (!line || !line->closed || line->n < 3) return 0;
  const double *xy = line->xy;
  double x0 = xy[0], y0 = xy[1], a = 0; /* relative to the first vertex: no cancellation
                                         * of large map coordinates */
  for (size_t k = 1; k + 1 < line->n; k++)
    a += (xy[2 * k] - x0) * (xy[2 * k + 3] - y0) - (xy[2 * k + 2] - x0) * (xy[2 * k + 1] - y0);
  return 0.5 * fabs(a);
}

int ih_score_is_dot(const ih_polyline *line, const ih_score_options *o) {
  return o && o->knoll_area > 0 && line && line->closed && line->n >= 3 &&
         ih_polyline_area(line) <= o->knoll_area;
}

double ih_score_line_energy(const ih_polyline *line, const ih_score_options *o) {
  return ih_score_is_dot(line, o) ? 0 : ih_polyline_energy(line);
}

double ih_score_set_energy(const ih_contour_set *set, const ih_score_options *o) {
  double s = 0;
  for (size_t i = 0; set && i < set->count; i++) s += ih_score_line_energy(&set->lines[i], o);
  return s;
}
