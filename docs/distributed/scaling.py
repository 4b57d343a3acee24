#!/usr/bin/env python3
"""Measured scaling of sharded bakes (docs/distributed.md).

Times (wall and CPU, with the 1-minute load average of each run on stderr), on this machine, the whole bake of docs/distributed/scaling.toml (RAYON_NUM_THREADS=1
and the default pool) against N = 1, 2 and 4 shards run as N concurrent `fiberlut bake --shard`
processes of one thread each, and the merge; checks that every merge is byte-identical to the
whole bake; prints medians over REPEATS runs as a Markdown table.

    cargo build --release --bin fiberlut
    python3 docs/distributed/scaling.py [REPEATS] [--setsid]     # default 3

--setsid starts every process in a session of its own, as separate jobs are: with the kernel's
autogroup scheduling (/proc/sys/kernel/sched_autogroup_enabled = 1) the processes of one session
share one session's CPU share, so on a loaded machine concurrent shards started from one shell
cannot run faster than one process.
"""
import filecmp
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
BIN = os.path.join(TARGET, "release", "fiberlut")
MANIFEST = os.path.join(ROOT, "docs", "distributed", "scaling.toml")


SETSID = False


def run_all(cmds, threads):
    """Run the commands concurrently; (wall seconds until the last one ends, CPU seconds of
    all of them, CPU seconds of the busiest one)."""
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    t0 = time.perf_counter()
    procs = {
        subprocess.Popen(c, env=env, stdout=subprocess.DEVNULL, start_new_session=SETSID).pid: c
        for c in cmds
    }
    cpu, busiest = 0.0, 0.0
    while procs:
        pid, status, ru = os.wait4(-1, 0)
        if pid not in procs:
            continue
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"failed: {procs[pid]}")
        c = ru.ru_utime + ru.ru_stime
        cpu += c
        busiest = max(busiest, c)
        del procs[pid]
    return time.perf_counter() - t0, cpu, busiest


def same_tree(a, b):
    names = sorted(os.listdir(a))
    if names != sorted(os.listdir(b)):
        return False
    _, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
    return not mismatch and not errors


def main():
    global SETSID
    args = [a for a in sys.argv[1:] if a != "--setsid"]
    SETSID = len(args) != len(sys.argv) - 1
    repeats = int(args[0]) if args else 3
    rows = {}
    for r in range(repeats):
        with tempfile.TemporaryDirectory() as w:
            def add(key, measured):
                wall, cpu, busiest = measured
                rows.setdefault(key, []).append((wall, cpu, busiest))
                load = os.getloadavg()[0]
                print(f"run {r + 1}: {key}: {wall:.2f} s wall, {cpu:.2f} s CPU, busiest process {busiest:.2f} s CPU, load {load:.1f}", file=sys.stderr)

            whole = os.path.join(w, "whole")
            add("whole bake, 1 thread", run_all([[BIN, "bake", MANIFEST, "--out", os.path.join(w, "whole1")]], 1))
            add("whole bake, default pool (2 threads)", run_all([[BIN, "bake", MANIFEST, "--out", whole]], None))
            for n in (1, 2, 4):
                sd = os.path.join(w, f"s{n}")
                cmds = [[BIN, "bake", MANIFEST, "--shard", f"{i}/{n}", "--out", sd] for i in range(n)]
                add(f"{n} shard{'s' if n > 1 else ''}, {n} at a time, 1 thread each", run_all(cmds, 1))
                out = os.path.join(w, f"m{n}")
                shards = [os.path.join(sd, f"shard-{i}-of-{n}.fls") for i in range(n)]
                add(f"merge of {n}", run_all([[BIN, "merge", *shards, "--out", out]], None))
                if not same_tree(whole, out):
                    sys.exit(f"merge of {n} shards differs from the whole bake")
    base = statistics.median(v[0] for v in rows["whole bake, 1 thread"])
    print(f"| run | median wall s ({repeats} runs) | wall s, every run | median CPU s, all processes | median CPU s, busiest process | wall speed-up vs whole bake, 1 thread |")
    print("|---|---|---|---|---|---|")
    for k, v in rows.items():
        m = statistics.median(x[0] for x in v)
        c = statistics.median(x[1] for x in v)
        b = statistics.median(x[2] for x in v)
        print(f"| {k} | {m:.2f} | {', '.join(f'{x[0]:.2f}' for x in v)} | {c:.2f} | {b:.2f} | {base / m:.2f} |")
    print("every merge was byte-identical to the whole bake", file=sys.stderr)


if __name__ == "__main__":
    main()
