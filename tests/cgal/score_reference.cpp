// tests/cgal/score_reference.cpp: a second, independent implementation of the contour
// score S_λ (thesis eq. 3.1) for tests/score/test_score_reference.sh (issue 16, item 2).
// Test-only: it is written from the convention documented in include/isohyp/score.h and
// include/isohyp/contour.h (the reader of contour files), not from src/score/, and it is
// built on other people's geometry code so that a shared mistake is unlikely:
//   - GDAL reads the true DEM T (GeoTIFF) and OGR the contour set (GeoJSON, GPKG, ...;
//     the level from a field named level, elev, elevation or z);
//   - GEOS brings the set to the normal form: clip to the rectangle of T's cell centres
//     (GEOSIntersection, the pieces of a cut line merged again with GEOSLineMerge), orient
//     every line so that higher ground is on its right (T sampled 0.2 pixel to either side
//     of its vertices) unless its feature declares its direction (a text field "higher":
//     "right" kept, "left" reversed; contour.h, as isohyp's own files write it), topology-preserving simplification at ε (GEOS's
//     TopologyPreservingSimplifier, Douglas-Peucker, rings first cut at the three anchors
//     contour.h documents so that they keep a triangle), then drop every line whose extent
//     (the diagonal of its bounding box) is under ε (--drop-first: before simplifying);
//   - CGAL triangulates the sites (every distinct vertex, value = its level, in integer
//     coordinates of 1/500 pixel, plus 4 ghosts at T's corner cell centres with T's value
//     and gradient 0) and interpolates with natural_neighbor_coordinates_2 and
//     sibson_c1_interpolation (Sibson's Z1, thesis eq. 2.9) at every cell centre.
// The gradients are NOT CGAL's sibson_gradient_fitting (thesis eq. 2.6) but those of
// thesis eq. 3.3 as score.h documents them, computed here: direction perpendicular to the
// bisector of the vertex's two segment directions (one at an open end), to the line's
// right; magnitude the largest (z_k - z_i)(u_ki . g)/|u_ki|^2 over the vertex's Delaunay
// neighbours k (from CGAL's triangulation), clamped below by min_slope (default
// interval / 50 m); when that largest slope is <= 0 and the largest along the opposite
// direction is > 0, the direction is turned round and that one taken (clamped alike). Energy F of a line: Σ θ_i² / m_i over its interior vertices (every
// vertex of a ring; θ the turning angle, m the mean of the two segment lengths), divided
// by its length. mse over T's valid cells; S = mse + λ Σ F, where a ring of the normal
// form enclosing at most --knoll-max (default 160, score.h's "Dots"; GEOSArea of the
// polygon it bounds) is a dot: F = 0, its vertices still sites.
//
// Usage: score_reference DEM CONTOURS [--interval I] [--lambda L] [--simplify EPS]
//                        [--min-slope S] [--knoll-max A] [--drop-first] [--lines]
// Prints one JSON object: S, mse, energy, lambda_energy, lines, cells, sites; --lines also
// lists every line (level, vertices, closed, F, extent) on stderr, the heaviest first.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Interpolation_gradient_fitting_traits_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/interpolation_functions.h>
#include <CGAL/natural_neighbor_coordinates_2.h>

#include <cpl_conv.h>
#include <gdal.h>
#include <geos_c.h>
#include <ogr_api.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_2<size_t, K> Vb;
typedef CGAL::Triangulation_data_structure_2<Vb> Tds;
typedef CGAL::Delaunay_triangulation_2<K, Tds> DT;
typedef K::Point_2 Point;
typedef K::FT FT;
typedef K::Vector_2 Vector;
typedef std::map<Point, FT, K::Less_xy_2> Value_map;
typedef std::map<Point, Vector, K::Less_xy_2> Gradient_map;
typedef CGAL::Interpolation_gradient_fitting_traits_2<K> Traits;

struct Line {
  double level;
  int declared = 0;  // the file's field "higher": +1 "right" (kept), -1 "left" (reversed
                     // when read), 0 none (oriented by T); contour.h's declared direction
  std::vector<double> xy;  // x0 y0 x1 y1 ...; a ring repeats its first vertex at the end
  bool closed() const {
    size_t n = xy.size() / 2;
    return n >= 4 && xy[0] == xy[2 * n - 2] && xy[1] == xy[2 * n - 1];
  }
};

static void die(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::fprintf(stderr, "score_reference: ");
  std::vfprintf(stderr, fmt, ap);
  std::fprintf(stderr, "\n");
  va_end(ap);
  std::exit(1);
}

struct Dem {
  int nx = 0, ny = 0;
  double gt[6];
  std::vector<double> z;  // NaN = missing
  double at(int i, int j) const { return z[(size_t)j * nx + i]; }
  // bilinear between cell centres; NaN when a corner is missing or outside
  double sample(double x, double y) const {
    double fx = (x - gt[0]) / gt[1] - 0.5, fy = (y - gt[3]) / gt[5] - 0.5;
    int i = (int)std::floor(fx), j = (int)std::floor(fy);
    if (i < 0) i = 0;
    if (j < 0) j = 0;
    if (i > nx - 2) i = nx - 2;
    if (j > ny - 2) j = ny - 2;
    double a = fx - i, b = fy - j;
    if (a < -1e-9 || b < -1e-9 || a > 1 + 1e-9 || b > 1 + 1e-9) return NAN;
    return (1 - a) * (1 - b) * at(i, j) + a * (1 - b) * at(i + 1, j) + (1 - a) * b * at(i, j + 1) +
           a * b * at(i + 1, j + 1);
  }
};

static Dem read_dem(const char *path) {
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
  if (!ds) die("%s: cannot open as a raster", path);
  Dem d;
  d.nx = GDALGetRasterXSize(ds);
  d.ny = GDALGetRasterYSize(ds);
  if (GDALGetGeoTransform(ds, d.gt) != CE_None) die("%s: no geotransform", path);
  if (d.gt[2] != 0 || d.gt[4] != 0 || std::fabs(std::fabs(d.gt[5]) - d.gt[1]) > 1e-9 * d.gt[1])
    die("%s: pixels must be square and north-up", path);
  if (d.nx < 2 || d.ny < 2) die("%s: smaller than 2x2", path);
  GDALRasterBandH b = GDALGetRasterBand(ds, 1);
  int has_nd = 0;
  double nd = GDALGetRasterNoDataValue(b, &has_nd);
  d.z.resize((size_t)d.nx * d.ny);
  if (GDALRasterIO(b, GF_Read, 0, 0, d.nx, d.ny, d.z.data(), d.nx, d.ny, GDT_Float64, 0, 0) !=
      CE_None)
    die("%s: read failed", path);
  for (double &v : d.z)
    if (!std::isfinite(v) || (has_nd && v == nd)) v = NAN;
  GDALClose(ds);
  return d;
}

static void reverse(Line &l) {
  size_t n = l.xy.size() / 2;
  for (size_t k = 0; k < n / 2; k++) {
    std::swap(l.xy[2 * k], l.xy[2 * (n - 1 - k)]);
    std::swap(l.xy[2 * k + 1], l.xy[2 * (n - 1 - k) + 1]);
  }
}

static void add_ogr_line(OGRGeometryH g, double level, int declared, std::vector<Line> &out) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  if (t == wkbLineString || t == wkbLinearRing) {
    Line l;
    l.level = level;
    l.declared = declared;
    int n = OGR_G_GetPointCount(g);
    for (int k = 0; k < n; k++) {
      double x = OGR_G_GetX(g, k), y = OGR_G_GetY(g, k);
      size_t m = l.xy.size();
      if (m >= 2 && l.xy[m - 2] == x && l.xy[m - 1] == y) continue;  // repeated vertex
      l.xy.push_back(x);
      l.xy.push_back(y);
    }
    if (declared < 0) reverse(l);
    if (l.xy.size() >= 4) out.push_back(l);
  } else if (t == wkbMultiLineString || t == wkbGeometryCollection || t == wkbPolygon ||
             t == wkbMultiPolygon) {
    for (int k = 0; k < OGR_G_GetGeometryCount(g); k++)
      add_ogr_line(OGR_G_GetGeometryRef(g, k), level, declared, out);
  }
}

static std::vector<Line> read_lines(const char *path) {
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
  if (!ds) die("%s: cannot open as vector data", path);
  std::vector<Line> out;
  for (int li = 0; li < GDALDatasetGetLayerCount(ds); li++) {
    OGRLayerH layer = GDALDatasetGetLayer(ds, li);
    OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
    int field = -1;
    for (const char *name : {"level", "elev", "elevation", "z"})
      if (field < 0) field = OGR_FD_GetFieldIndex(defn, name);  // case-insensitive
    if (field < 0) die("%s: layer %d has no level field (level, elev, elevation, z)", path, li);
    int higher = OGR_FD_GetFieldIndex(defn, "higher");  // the declared direction
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while ((f = OGR_L_GetNextFeature(layer)) != nullptr) {
      OGRGeometryH g = OGR_F_GetGeometryRef(f);
      int declared = 0;
      if (higher >= 0 && OGR_F_IsFieldSetAndNotNull(f, higher)) {
        std::string h = OGR_F_GetFieldAsString(f, higher);
        for (char &c : h) c = (char)std::tolower((unsigned char)c);
        declared = h == "right" ? 1 : h == "left" ? -1 : 0;
      }
      if (g && OGR_F_IsFieldSetAndNotNull(f, field))
        add_ogr_line(g, OGR_F_GetFieldAsDouble(f, field), declared, out);
      OGR_F_Destroy(f);
    }
  }
  GDALClose(ds);
  return out;
}

static GEOSContextHandle_t G;

static GEOSGeometry *to_geos(const Line &l) {
  size_t n = l.xy.size() / 2;
  GEOSCoordSequence *cs = GEOSCoordSeq_create_r(G, (unsigned)n, 2);
  for (size_t k = 0; k < n; k++) GEOSCoordSeq_setXY_r(G, cs, (unsigned)k, l.xy[2 * k], l.xy[2 * k + 1]);
  return GEOSGeom_createLineString_r(G, cs);
}

static void from_geos(const GEOSGeometry *g, double level, std::vector<Line> &out,
                      int declared = 0) {
  int t = GEOSGeomTypeId_r(G, g);
  if (t == GEOS_LINESTRING || t == GEOS_LINEARRING) {
    const GEOSCoordSequence *cs = GEOSGeom_getCoordSeq_r(G, g);
    unsigned n = 0;
    GEOSCoordSeq_getSize_r(G, cs, &n);
    Line l;
    l.level = level;
    l.declared = declared;
    for (unsigned k = 0; k < n; k++) {
      double x, y;
      GEOSCoordSeq_getXY_r(G, cs, k, &x, &y);
      size_t m = l.xy.size();
      if (m >= 2 && l.xy[m - 2] == x && l.xy[m - 1] == y) continue;
      l.xy.push_back(x);
      l.xy.push_back(y);
    }
    if (l.xy.size() >= 4) out.push_back(l);
  } else if (t == GEOS_MULTILINESTRING || t == GEOS_GEOMETRYCOLLECTION) {
    for (int k = 0; k < GEOSGetNumGeometries_r(G, g); k++)
      from_geos(GEOSGetGeometryN_r(G, g, k), level, out, declared);
  }  // points (a line touching the box at one point) are not lines
}

static double extent(const Line &l) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (size_t k = 0; k < l.xy.size(); k += 2) {
    x0 = std::fmin(x0, l.xy[k]);
    x1 = std::fmax(x1, l.xy[k]);
    y0 = std::fmin(y0, l.xy[k + 1]);
    y1 = std::fmax(y1, l.xy[k + 1]);
  }
  return std::hypot(x1 - x0, y1 - y0);
}

static std::vector<Line> drop_small(const std::vector<Line> &in, double eps) {
  std::vector<Line> out;
  for (const Line &l : in)
    if (eps <= 0 || extent(l) >= eps) out.push_back(l);
  return out;
}

// The three anchors of a ring (vertex indices 0 < a < b < n-1, then n-1, the closing
// vertex): vertex 0, the vertex farthest from it, the vertex farthest from the segment
// between those two. Empty for an open line or a degenerate ring.
static std::vector<size_t> anchors(const Line &l) {
  if (!l.closed()) return {};
  size_t n = l.xy.size() / 2;
  double x0 = l.xy[0], y0 = l.xy[1];
  size_t a = 0;
  double best = 0;
  for (size_t k = 1; k + 1 < n; k++) {
    double d = std::hypot(l.xy[2 * k] - x0, l.xy[2 * k + 1] - y0);
    if (d > best) best = d, a = k;
  }
  if (a == 0) return {};
  double ax = l.xy[2 * a], ay = l.xy[2 * a + 1], dx = ax - x0, dy = ay - y0;
  double L2 = dx * dx + dy * dy;
  size_t b = 0;
  best = -1;
  for (size_t k = 1; k + 1 < n; k++) {
    if (k == a) continue;
    double px = l.xy[2 * k] - x0, py = l.xy[2 * k + 1] - y0;
    double t = std::fmax(0.0, std::fmin(1.0, (px * dx + py * dy) / L2));
    double d = std::hypot(px - t * dx, py - t * dy);
    if (d > best) best = d, b = k;
  }
  if (b == 0) return {};
  size_t lo = std::min(a, b), hi = std::max(a, b);
  return {0, lo, hi, n - 1};
}

// Higher ground on the right: T 0.2 pixel to the right and to the left of every vertex
// (normal of the local direction) votes by its side of the level; on a ring less than
// 0.8 pixel wide or high, a quarter of the smaller of the two (contour.h).
static void orient(Line &l, const Dem &T) {
  size_t n = l.xy.size() / 2;
  double h = 0.2 * T.gt[1];
  if (l.closed()) {
    double w = 0, hh = 0, x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t k = 0; k < n; k++) {
      x0 = std::fmin(x0, l.xy[2 * k]), x1 = std::fmax(x1, l.xy[2 * k]);
      y0 = std::fmin(y0, l.xy[2 * k + 1]), y1 = std::fmax(y1, l.xy[2 * k + 1]);
    }
    w = x1 - x0, hh = y1 - y0;
    h = std::fmin(h, 0.25 * std::fmin(w, hh));
  }
  long vote = 0;
  for (size_t k = 0; k < n; k++) {
    size_t a = k > 0 ? k - 1 : k, b = k + 1 < n ? k + 1 : k;
    double dx = l.xy[2 * b] - l.xy[2 * a], dy = l.xy[2 * b + 1] - l.xy[2 * a + 1];
    double len = std::hypot(dx, dy);
    if (len == 0) continue;
    double rx = dy / len, ry = -dx / len;  // right of the direction
    double x = l.xy[2 * k], y = l.xy[2 * k + 1];
    double zr = T.sample(x + h * rx, y + h * ry), zl = T.sample(x - h * rx, y - h * ry);
    if (std::isfinite(zr)) vote += zr > l.level ? 1 : zr < l.level ? -1 : 0;
    if (std::isfinite(zl)) vote += zl < l.level ? 1 : zl > l.level ? -1 : 0;
  }
  if (vote < 0) {
    for (size_t k = 0; k < n / 2; k++) {
      std::swap(l.xy[2 * k], l.xy[2 * (n - 1 - k)]);
      std::swap(l.xy[2 * k + 1], l.xy[2 * (n - 1 - k) + 1]);
    }
  }
}

// The area a ring encloses, by GEOS (the polygon the ring bounds); 0 for an open line.
static double ring_area(const Line &l) {
  if (!l.closed()) return 0;
  size_t n = l.xy.size() / 2;
  GEOSCoordSequence *cs = GEOSCoordSeq_create_r(G, (unsigned)n, 2);
  for (size_t k = 0; k < n; k++) GEOSCoordSeq_setXY_r(G, cs, (unsigned)k, l.xy[2 * k], l.xy[2 * k + 1]);
  GEOSGeometry *ring = GEOSGeom_createLinearRing_r(G, cs);
  if (!ring) return 0;
  GEOSGeometry *poly = GEOSGeom_createPolygon_r(G, ring, nullptr, 0);
  double a = 0;
  if (!poly || !GEOSArea_r(G, poly, &a)) a = 0;
  if (poly) GEOSGeom_destroy_r(G, poly);
  return a;
}

// F = Σ θ² / m / length (score.h), on the line's own coordinates.
static double energy(const Line &l) {
  std::vector<double> p;  // distinct consecutive vertices
  for (size_t k = 0; k < l.xy.size(); k += 2) {
    size_t m = p.size();
    if (m >= 2 && p[m - 2] == l.xy[k] && p[m - 1] == l.xy[k + 1]) continue;
    p.push_back(l.xy[k]);
    p.push_back(l.xy[k + 1]);
  }
  bool ring = l.closed();
  size_t n = p.size() / 2;
  if (ring) n--;  // the closing vertex repeats the first
  if (n < 3) return 0;
  auto X = [&](size_t k) { return p[2 * (k % n)]; };
  auto Y = [&](size_t k) { return p[2 * (k % n) + 1]; };
  size_t segs = ring ? n : n - 1;
  double length = 0;
  for (size_t k = 0; k < segs; k++) length += std::hypot(X(k + 1) - X(k), Y(k + 1) - Y(k));
  double sum = 0;
  size_t first = ring ? 0 : 1, last = ring ? n : n - 1;  // vertices [first, last)
  for (size_t k = first; k < last; k++) {
    size_t a = (k + n - 1) % n, c = (k + 1) % n;
    double ux = X(k) - X(a), uy = Y(k) - Y(a), vx = X(c) - X(k), vy = Y(c) - Y(k);
    double lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
    double th = std::atan2(std::fabs(ux * vy - uy * vx), ux * vx + uy * vy);
    sum += th * th / (0.5 * (lu + lv));
  }
  return length > 0 ? sum / length : 0;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: score_reference DEM CONTOURS [--interval I] [--lambda L] [--simplify EPS]"
                 " [--min-slope S] [--knoll-max A] [--drop-first]\n");
    return 2;
  }
  double interval = 5, lambda = 0.01, eps = 0.1, min_slope = NAN, knoll_max = 160;
  bool drop_first = false, list = false;
  for (int a = 3; a < argc; a++) {
    std::string o = argv[a];
    if (o == "--drop-first" || o == "--lines") {
      (o == "--lines" ? list : drop_first) = true;
      continue;
    }
    if (a + 1 >= argc) die("%s needs a value", o.c_str());
    double v = std::atof(argv[++a]);
    if (o == "--interval") interval = v;
    else if (o == "--lambda") lambda = v;
    else if (o == "--simplify") eps = v;
    else if (o == "--min-slope") min_slope = v;
    else if (o == "--knoll-max") knoll_max = v;
    else die("unknown option %s", o.c_str());
  }
  if (!(interval > 0)) die("--interval must be > 0");
  if (std::isnan(min_slope)) min_slope = interval / 50.0;

  GDALAllRegister();
  G = GEOS_init_r();
  Dem T = read_dem(argv[1]);
  std::vector<Line> in = read_lines(argv[2]);
  const double px = T.gt[1];
  const double xa = T.gt[0] + 0.5 * px, xb = T.gt[0] + (T.nx - 0.5) * px;
  const double ya = T.gt[3] + 0.5 * T.gt[5], yb = T.gt[3] + (T.ny - 0.5) * T.gt[5];
  const double xmin = std::fmin(xa, xb), xmax = std::fmax(xa, xb);
  const double ymin = std::fmin(ya, yb), ymax = std::fmax(ya, yb);

  // 1. clip to the rectangle of cell centres
  GEOSCoordSequence *bs = GEOSCoordSeq_create_r(G, 5, 2);
  double bx[5] = {xmin, xmax, xmax, xmin, xmin}, by[5] = {ymin, ymin, ymax, ymax, ymin};
  for (unsigned k = 0; k < 5; k++) GEOSCoordSeq_setXY_r(G, bs, k, bx[k], by[k]);
  GEOSGeometry *box = GEOSGeom_createPolygon_r(G, GEOSGeom_createLinearRing_r(G, bs), nullptr, 0);
  std::vector<Line> clipped;
  for (const Line &l : in) {
    GEOSGeometry *g = to_geos(l);
    GEOSGeometry *c = GEOSIntersection_r(G, g, box);
    if (!c) die("GEOS intersection failed");
    GEOSGeometry *m = GEOSLineMerge_r(G, c);  // the pieces of a cut ring back into one
    from_geos(m ? m : c, l.level, clipped, l.declared);
    GEOSGeom_destroy_r(G, g);
    GEOSGeom_destroy_r(G, c);
    if (m) GEOSGeom_destroy_r(G, m);
  }
  for (Line &l : clipped)
    if (!l.declared) orient(l, T);  // a declared direction is the file's (contour.h)
  if (drop_first) clipped = drop_small(clipped, eps);

  // 2. topology-preserving simplification of the whole set together, 3. drop under eps
  //    Rings are cut at three anchors first, as contour.h and src/contour/simplify.c
  //    document (vertex 0, the vertex farthest from it, the vertex farthest from the
  //    segment between those two), so that a ring keeps at least a triangle; GEOS then
  //    simplifies the open pieces (keeping their ends) and they are joined again.
  std::vector<Line> lines;
  if (eps > 0 && !clipped.empty()) {
    std::vector<GEOSGeometry *> parts;
    std::vector<size_t> first_part;  // line -> its first part; a ring has 3
    for (const Line &l : clipped) {
      first_part.push_back(parts.size());
      std::vector<size_t> cut = anchors(l);
      if (cut.empty()) {
        parts.push_back(to_geos(l));
        continue;
      }
      for (int k = 0; k < 3; k++) {
        Line piece;
        piece.level = l.level;
        piece.xy.assign(l.xy.begin() + 2 * cut[k], l.xy.begin() + 2 * cut[k + 1] + 2);
        parts.push_back(to_geos(piece));
      }
    }
    first_part.push_back(parts.size());
    GEOSGeometry *coll = GEOSGeom_createCollection_r(G, GEOS_MULTILINESTRING, parts.data(),
                                                     (unsigned)parts.size());
    GEOSGeometry *s = GEOSTopologyPreserveSimplify_r(G, coll, eps);
    if (!s || GEOSGetNumGeometries_r(G, s) != (int)parts.size()) die("GEOS simplification failed");
    for (size_t k = 0; k < clipped.size(); k++) {
      Line joined;
      joined.level = clipped[k].level;
      for (size_t p = first_part[k]; p < first_part[k + 1]; p++) {
        std::vector<Line> one;
        from_geos(GEOSGetGeometryN_r(G, s, (int)p), joined.level, one);
        if (one.size() != 1) die("GEOS simplification lost a line");
        size_t skip = joined.xy.empty() ? 0 : 2;  // the shared anchor once
        joined.xy.insert(joined.xy.end(), one[0].xy.begin() + skip, one[0].xy.end());
      }
      lines.push_back(joined);
    }
    GEOSGeom_destroy_r(G, s);
    GEOSGeom_destroy_r(G, coll);
    lines = drop_small(lines, eps);
  } else {
    lines = clipped;
  }

  // 4. sites in integer coordinates of 1/500 pixel (the unit u = px / 500 m)
  const double q = 500.0 / px;
  struct Site {
    double z;
    double gx = 0, gy = 0;  // unit direction of the gradient (0 for ghosts)
    bool ghost;
  };
  std::vector<Site> sites;
  std::vector<Point> pts;
  std::map<std::pair<long long, long long>, size_t> index;
  auto add_site = [&](double x, double y, double z, double gx, double gy, bool ghost) {
    long long X = std::llround((x - xmin) * q), Y = std::llround((y - ymin) * q);
    if (index.count({X, Y})) return;  // a vertex already there: the first one stays
    index[{X, Y}] = sites.size();
    sites.push_back(Site{z, gx, gy, ghost});
    pts.push_back(Point((double)X, (double)Y));
  };
  for (const Line &l : lines) {
    size_t n = l.xy.size() / 2;
    bool ring = l.closed();
    size_t m = ring ? n - 1 : n;
    for (size_t k = 0; k < m; k++) {
      double x = l.xy[2 * k], y = l.xy[2 * k + 1];
      double bxs = 0, bys = 0;  // bisector of the unit directions of the two segments
      bool has_prev = ring || k > 0, has_next = ring || k + 1 < m;
      if (has_prev) {
        size_t a = (k + m - 1) % m;
        double dx = x - l.xy[2 * a], dy = y - l.xy[2 * a + 1], d = std::hypot(dx, dy);
        if (d > 0) bxs += dx / d, bys += dy / d;
      }
      if (has_next) {
        size_t c = (k + 1) % m;
        double dx = l.xy[2 * c] - x, dy = l.xy[2 * c + 1] - y, d = std::hypot(dx, dy);
        if (d > 0) bxs += dx / d, bys += dy / d;
      }
      double d = std::hypot(bxs, bys);
      double gx = 0, gy = 0;
      if (d > 0) gx = bys / d, gy = -bxs / d;  // right of the direction: uphill
      add_site(x, y, l.level, gx, gy, false);
    }
  }
  // ghosts at the corner cell centres, T there (or the nearest valid sample)
  int ci[4] = {0, T.nx - 1, 0, T.nx - 1}, cj[4] = {0, 0, T.ny - 1, T.ny - 1};
  for (int c = 0; c < 4; c++) {
    double z = T.at(ci[c], cj[c]);
    if (std::isnan(z)) {
      double best = INFINITY;
      for (int j = 0; j < T.ny; j++)
        for (int i = 0; i < T.nx; i++) {
          double v = T.at(i, j), dd = std::hypot(i - ci[c], j - cj[c]);
          if (!std::isnan(v) && dd < best) best = dd, z = v;
        }
      if (std::isnan(z)) die("%s: no valid sample", argv[1]);
    }
    add_site(T.gt[0] + (ci[c] + 0.5) * px, T.gt[3] + (cj[c] + 0.5) * T.gt[5], z, 0, 0, true);
  }

  DT dt;
  std::vector<std::pair<Point, size_t>> ins;
  for (size_t k = 0; k < pts.size(); k++) ins.push_back({pts[k], k});
  dt.insert(ins.begin(), ins.end());

  // 5. gradients (thesis eq. 3.3), in z per unit u
  const double s_u = min_slope / q;
  Value_map values;
  Gradient_map grads;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const Site &si = sites[v->info()];
    Vector g(0, 0);
    if (!si.ghost && (si.gx != 0 || si.gy != 0)) {
      double l = -INFINITY, r = -INFINITY;  // the largest slope along g, along -g
      auto c = dt.incident_vertices(v), done = c;
      do {
        if (dt.is_infinite(c)) continue;
        double ux = c->point().x() - v->point().x(), uy = c->point().y() - v->point().y();
        double zk = sites[c->info()].z;
        double sl = (zk - si.z) * (ux * si.gx + uy * si.gy) / (ux * ux + uy * uy);
        l = std::fmax(l, sl);
        r = std::fmax(r, -sl);
      } while (++c != done);
      // no neighbour rises along g but one does along -g: the neighbours turn it round
      double mag = l <= 0 && r > 0 ? -std::fmax(r, s_u) : std::fmax(l, s_u);
      g = Vector(mag * si.gx, mag * si.gy);
    }
    values[v->point()] = si.z;
    grads[v->point()] = g;
  }

  // 6. Z1 at every valid cell centre, mse
  double sse = 0;
  size_t cells = 0;
  std::vector<std::pair<Point, FT>> coords;
  for (int j = 0; j < T.ny; j++) {
    double yc = T.gt[3] + (j + 0.5) * T.gt[5];
    for (int i = 0; i < T.nx; i++) {
      double t = T.at(i, j);
      if (std::isnan(t)) continue;
      double xc = T.gt[0] + (i + 0.5) * px;
      Point p((double)std::llround((xc - xmin) * q), (double)std::llround((yc - ymin) * q));
      coords.clear();
      auto r = CGAL::natural_neighbor_coordinates_2(dt, p, std::back_inserter(coords));
      if (!r.third) die("cell %d %d outside the hull of the sites", i, j);
      auto v = CGAL::sibson_c1_interpolation(coords.begin(), coords.end(), r.second, p,
                                             CGAL::Data_access<Value_map>(values),
                                             CGAL::Data_access<Gradient_map>(grads), Traits());
      if (!v.second) die("cell %d %d: no interpolated value", i, j);
      double e = t - v.first;
      sse += e * e;
      cells++;
    }
  }
  if (cells == 0) die("%s: no valid cell", argv[1]);
  double mse = sse / (double)cells, E = 0;
  std::vector<std::pair<double, size_t>> by_f;
  for (size_t k = 0; k < lines.size(); k++) {
    bool dot = knoll_max > 0 && lines[k].closed() && ring_area(lines[k]) <= knoll_max;
    by_f.push_back({dot ? 0.0 : energy(lines[k]), k});
    E += by_f.back().first;
  }
  if (list) {  // the heaviest lines, for a comparison with `isohyp score --lines`
    std::sort(by_f.rbegin(), by_f.rend());
    for (const auto &f : by_f) {
      const Line &l = lines[f.second];
      std::fprintf(stderr, "level %g vertices %zu closed %d F %.10g extent %.6g\n", l.level,
                   l.xy.size() / 2, l.closed() ? 1 : 0, f.first, extent(l));
    }
  }
  std::printf("{\"S\": %.10g, \"mse\": %.10g, \"energy\": %.10g, \"lambda_energy\": %.10g, "
              "\"lines\": %zu, \"cells\": %zu, \"sites\": %zu}\n",
              mse + lambda * E, mse, E, lambda * E, lines.size(), cells, sites.size());
  GEOSGeom_destroy_r(G, box);
  GEOS_finish_r(G);
  return 0;
}
