"""tests/water/geojson_water.py: the water areas of a map's GeoJSON read back in plain
Python, for the water tests' shell scripts (test_water_lidar.sh, test_water_shallow_lidar.sh,
test_water_gaps.sh): planar ring areas (the shoelace formula), point in polygon with holes
(even-odd ray casting), and how many contour vertices (101, 102, 103) lie inside a set of
polygons, the "no contours inside water" check. Independent of isohyp's own geometry."""
import json


def features(path):
    return json.load(open(path))['features']


def ring_area(r):
    return abs(sum(r[k][0] * r[k + 1][1] - r[k + 1][0] * r[k][1] for k in range(len(r) - 1))) / 2


def poly_area(rings):
    return ring_area(rings[0]) - sum(ring_area(h) for h in rings[1:])


def inside(x, y, ring):
    c = False
    for k in range(len(ring) - 1):
        (x1, y1), (x2, y2) = ring[k][:2], ring[k + 1][:2]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            c = not c
    return c


def in_poly(x, y, rings):
    return inside(x, y, rings[0]) and not any(inside(x, y, h) for h in rings[1:])


def polygons(feats, code):
    """the coordinates of the Polygon features of `code`"""
    return [f['geometry']['coordinates'] for f in feats
            if f['properties']['code'] == code and f['geometry']['type'] == 'Polygon']


def contour_vertices_in(feats, polys):
    """the vertices of the contour lines (101-103) of feats inside any of polys"""
    n = 0
    for f in feats:
        if f['properties']['code'] not in ('101', '102', '103') or not polys:
            continue
        g = f['geometry']
        for part in [g['coordinates']] if g['type'] == 'LineString' else g['coordinates']:
            n += sum(any(in_poly(p[0], p[1], r) for r in polys) for p in part)
    return n
