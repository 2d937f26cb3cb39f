#!/usr/bin/env python3
# tests/cluster/standin_isohyp.py: a stand-in for the isohyp program in the Slurm tests
# (tests/cluster/test_slurm_local.sh), doing what docs/cluster.md's contract asks of
# `isohyp run` and `isohyp merge` without computing a map, so that the job chain that
# `isohyp slurm` writes can be tested on its own, in seconds:
#   run PLAN --wave W --array-index K   the K-th unit (by id) of wave W: skipped when
#       units/NAME/unit.json exists; else built in units/.NAME.tmp-PID/ (stale ones of dead
#       processes removed first) and renamed to units/NAME, unit.json written last.
#   merge PLAN -o OUT                   refuses (exit 1, names them) when units are missing;
#       else OUT lists the units' names, one a line, in id order.
# Each start and end goes to PLANDIR/standin-runs.log with a timestamp, the task's restart
# count and whether every unit of the earlier waves was done when it started (the order
# that afterok must give). The unit named in $STANDIN_SLOW_UNIT sleeps 120 s on its first
# attempt ($SLURM_RESTART_COUNT unset or 0), so that the test can requeue it mid-run;
# the one in $STANDIN_LONG_UNIT sleeps 8 s (long enough for the scheduler to start later
# waves on the free CPUs, were they not held back); the others $STANDIN_SLEEP seconds
# (default 0.3).
import json, os, sys, time

def log(plan_dir, *words):
    line = " ".join(str(w) for w in words) + "\n"
    fd = os.open(os.path.join(plan_dir, "standin-runs.log"), os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    os.write(fd, line.encode())
    os.close(fd)

def load(plan_path):
    with open(plan_path) as f:
        plan = json.load(f)
    return plan, os.path.dirname(os.path.abspath(plan_path))

def done(plan_dir, unit):
    return os.path.exists(os.path.join(plan_dir, unit["dir"], "unit.json"))

def run(plan_path, wave, index):
    plan, plan_dir = load(plan_path)
    units = sorted((u for u in plan["units"] if u["wave"] == wave), key=lambda u: u["id"])
    if not 0 <= index < len(units):
        print(f"standin run: {plan_path}: wave {wave} has {len(units)} units, no index {index}", file=sys.stderr)
        return 1
    u = units[index]
    restart = os.environ.get("SLURM_RESTART_COUNT", "0") or "0"
    final = os.path.join(plan_dir, u["dir"])
    if done(plan_dir, u):
        log(plan_dir, "skip", wave, index, u["name"], time.time(), restart)
        return 0
    earlier_done = all(done(plan_dir, v) for v in plan["units"] if v["wave"] < wave)
    log(plan_dir, "start", wave, index, u["name"], time.time(), restart, "order-ok" if earlier_done else "order-violated")
    parent, name = os.path.split(final)
    os.makedirs(parent, exist_ok=True)
    for entry in os.listdir(parent):  # temporaries of dead runs
        if entry.startswith("." + name + ".tmp-"):
            pid = int(entry.rsplit("-", 1)[1])
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                d = os.path.join(parent, entry)
                for f in os.listdir(d):
                    os.unlink(os.path.join(d, f))
                os.rmdir(d)
    tmp = os.path.join(parent, f".{name}.tmp-{os.getpid()}")
    os.mkdir(tmp)
    with open(os.path.join(tmp, "objects.txt"), "w") as f:
        f.write(f"{u['id']} {u['name']}\n")
    slow = os.environ.get("STANDIN_SLOW_UNIT") == u["name"] and restart == "0"
    long = os.environ.get("STANDIN_LONG_UNIT") == u["name"]
    time.sleep(120 if slow else 8 if long else float(os.environ.get("STANDIN_SLEEP", "0.3")))
    with open(os.path.join(tmp, "unit.json"), "w") as f:
        json.dump({"id": u["id"], "name": u["name"], "status": "done"}, f)
    os.rename(tmp, final)
    log(plan_dir, "done", wave, index, u["name"], time.time(), restart)
    return 0

def merge(plan_path, out):
    plan, plan_dir = load(plan_path)
    missing = [u["name"] for u in plan["units"] if not done(plan_dir, u)]
    if missing:
        print(f"standin merge: {plan_path}: units not done: {' '.join(missing)}", file=sys.stderr)
        return 1
    with open(out + ".tmp", "w") as f:
        for u in sorted(plan["units"], key=lambda u: u["id"]):
            with open(os.path.join(plan_dir, u["dir"], "objects.txt")) as g:
                f.write(g.read())
    os.rename(out + ".tmp", out)
    log(plan_dir, "merge", time.time())
    return 0

def main(a):
    if len(a) == 6 and a[0] == "run" and a[2] == "--wave" and a[4] == "--array-index":
        return run(a[1], int(a[3]), int(a[5]))
    if len(a) == 4 and a[0] == "merge" and a[2] == "-o":
        return merge(a[1], a[3])
    print("usage: standin_isohyp.py run PLAN --wave W --array-index K | merge PLAN -o OUT", file=sys.stderr)
    return 2

sys.exit(main(sys.argv[1:]))
