#!/usr/bin/env python3
"""bench/area_balance.py AREA.csv [AREA.csv ...]: do the two terms of S_lambda balance over
whole map areas? (issue 16 item 6; docs/quality.md, "Balance of the two terms").

The thesis (../shared/seed/thesis.txt, chapter 4, after eq. 4.1) chose lambda = 0.01 because
it "was found to make the contributions of the error and squigginess term roughly equal".
This reads the rows bench/quality_area.sh writes (one per source, interval and method, with
mse and lambda_energy of `isohyp score` against the whole DEM) and prints, per method (raw,
smooth, optimize, kp) and interval, over the areas: the medians of mse and lambda*energy,
the median, min and max of lambda*energy / mse, how many areas have the two terms within a
factor 2 of each other, and the balancing lambda: the lambda at which the two terms of the
median area would be equal, lambda * mse / (lambda*energy) (exact for sets that do not
depend on lambda: raw, smooth, KP; for optimize a first-order figure, since its set would
change with lambda). A second table gives each area's balancing lambda (left out beyond 60
areas). Several CSVs (the chunks of one experiment) are read as one; a source/interval/method
seen twice keeps the last. bench/bench_quality's per-tile quality.csv has the same columns:
given one, each tile (tile_col, tile_row) counts as an area. Python standard library only; bench/score_balance.sh does the same per 256^2 tile.
"""
import csv
import statistics as st
import sys

LAMBDA = 0.01  # isohyp score's default, the thesis's value; the CSV has no lambda column
METHODS = ["raw", "smooth", "optimize", "kp"]


def fmt(x):
    if x is None:
        return "–"
    if x != 0 and (abs(x) >= 1e3 or abs(x) < 1e-2):
        return "%.2g" % x
    return "%.3g" % x


def main(argv):
    if len(argv) < 2:
        sys.exit("usage: area_balance.py AREA.csv [AREA.csv ...]")
    rows, order = {}, []
    for path in argv[1:]:
        for r in csv.DictReader(open(path)):
            if r["status"] != "ok" or r["method"] not in METHODS:
                continue
            src = r["source"]
            if r.get("tile_col"):
                src += " c%s r%s" % (r["tile_col"], r["tile_row"])
            key = (src, r["interval"])
            if key not in order:
                order.append(key)
            rows[key + (r["method"],)] = (float(r["mse"]), float(r["lambda_energy"]))
    out = []
    p = out.append
    p("| method | interval | areas | median mse | median λ·energy | λ·energy / mse: median (min–max) "
      "| within 2× | balancing λ (median) |")
    p("|---|---:|---:|---:|---:|---:|---:|---:|")
    for m in METHODS:
        for iv in sorted({k[1] for k in order}, key=lambda v: -float(v)):
            v = [rows[k + (m,)] for k in order if k[1] == iv and k + (m,) in rows]
            if not v:
                continue
            q = [le / ms for ms, le in v if ms > 0]
            lam = [LAMBDA * ms / le for ms, le in v if le > 0]
            within = sum(1 for x in q if 0.5 <= x <= 2)
            p("| %s | %s | %d | %s | %s | %s (%s–%s) | %d/%d | %s |" % (
                m, iv, len(v), fmt(st.median(x[0] for x in v)), fmt(st.median(x[1] for x in v)),
                fmt(st.median(q)), fmt(min(q)), fmt(max(q)), within, len(q),
                fmt(st.median(lam)) if lam else "–"))
    if len(order) > 60:
        sys.stdout.write("\n".join(out) + "\n")
        return
    p("")
    p("Balancing λ of each area (λ·mse / λ·energy; ∞: no energy at all):")
    p("")
    p("| source | interval | " + " | ".join(METHODS) + " |")
    p("|---|---:|" + "---:|" * len(METHODS))
    for key in order:
        cells = []
        for m in METHODS:
            x = rows.get(key + (m,))
            cells.append("–" if x is None else ("∞" if x[1] <= 0 else fmt(LAMBDA * x[0] / x[1])))
        p("| %s | %s | %s |" % (key[0], key[1], " | ".join(cells)))
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv)
