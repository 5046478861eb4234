#!/usr/bin/env python3
"""Runs a rapier-rods sweep on HyperQueue: one task per unfinished variant.

    python3 tools/hq_sweep.py SWEEP.json --out DIR [--bin PATH] [--retry-failed]
        [--local-cluster [--workers N] [--cores C]] [--server-dir HQ_SERVER_DIR]
        [--cpus-per-task K] [--time-request SECONDS]

1. `rapier-rods sweep SWEEP.json --out DIR --prepare` checks every variant, makes the folders
   and lists the unfinished ones in DIR/pending.txt (nothing runs if the sweep file is bad).
2. One HyperQueue task per listed folder runs `rapier-rods variant DIR/variants/ID`, which runs
   the variant's scene (`rapier-rods run scene.json --out run --quiet`) and writes its
   completion marker status.json last; its HQ output goes to hq.stdout / hq.stderr there.
3. `rapier-rods sweep SWEEP.json --out DIR --collect` writes DIR/manifest.csv, the same bytes
   as a local `rapier-rods sweep` of the same file.

With --local-cluster the script starts a HyperQueue server and worker(s) on this machine
(the `hyperqueue` Python package embeds both) and stops them at the end; otherwise it connects
to a running server (`hq server start`, workers from `hq worker start` or `hq alloc add`),
found in --server-dir or HQ's default (~/.hq-server, or $HQ_SERVER_DIR). The Python package
must be the server's version (pip install hyperqueue==X for hq X).

Writes DIR/hq_timings.json (tasks, wall time from submission to the last task's end, the
tasks' own run times) and exits with the collect step's code: 0 when every variant is done.
See docs/sweeps.md.
"""

import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def fail(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def program(name):
    """The rapier-rods binary as an absolute path: HQ workers start tasks in their own cwd."""
    found = shutil.which(name) if os.sep not in name else name
    if not found or not os.path.isfile(found) or not os.access(found, os.X_OK):
        fail(f"--bin {name}: not an executable file (build it with `cargo build --release`)")
    return str(Path(found).resolve())


def sweep(binary, args):
    """Runs `rapier-rods sweep ...`; returns its exit code (its output goes to ours)."""
    return subprocess.run([binary, "sweep", *args]).returncode


def submit(client, binary, folders, cpus, time_request):
    from hyperqueue import Job
    from hyperqueue.ffi.protocol import ResourceRequest

    # max_fails=None: a failed variant is recorded by its marker and must not cancel the rest.
    job = Job(name="rapier-rods sweep", max_fails=None)
    min_time = datetime.timedelta(seconds=time_request) if time_request else None
    for folder in folders:
        job.program(
            [binary, "variant", folder],
            cwd=folder,
            stdout=os.path.join(folder, "hq.stdout"),
            stderr=os.path.join(folder, "hq.stderr"),
            name=os.path.basename(folder),
            resources=ResourceRequest(cpus=cpus, min_time=min_time),
        )
    started = time.monotonic()
    submitted = client.submit(job)
    ok = client.wait_for_jobs([submitted], raise_on_error=False)
    elapsed = time.monotonic() - started
    failed = {} if ok else client.get_failed_tasks(submitted)
    for task_id, ctx in sorted(failed.items()):
        print(f"HyperQueue task {task_id} ({folders[task_id]}) failed: {ctx.error}", file=sys.stderr)
    return elapsed, len(failed)


def task_times(folders):
    """Each variant's own run time (s) from its marker, where it wrote one."""
    times = []
    for folder in folders:
        try:
            with open(os.path.join(folder, "status.json")) as f:
                times.append(json.load(f)["wall_time_s"])
        except (OSError, ValueError, KeyError):
            pass
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", help="the sweep file (JSON)")
    p.add_argument("--out", required=True, help="the sweep folder")
    p.add_argument("--bin", default="rapier-rods", help="the rapier-rods binary (default: on PATH)")
    p.add_argument("--retry-failed", action="store_true", help="run failed variants again")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--local-cluster", action="store_true",
                       help="start a HyperQueue server and workers here for this sweep")
    where.add_argument("--server-dir", help="server directory of a running hq server")
    p.add_argument("--workers", type=int, default=1, help="workers of --local-cluster (default 1)")
    p.add_argument("--cores", type=int, default=None,
                   help="cores of each --local-cluster worker (default: all)")
    p.add_argument("--cpus-per-task", type=int, default=1, help="CPUs each variant asks for")
    p.add_argument("--time-request", type=float, default=None,
                   help="seconds each task needs (HQ's min_time: schedules tasks only into "
                        "allocations with that much time left)")
    args = p.parse_args()
    for name, value in [("--workers", args.workers), ("--cpus-per-task", args.cpus_per_task)]:
        if value < 1:
            fail(f"{name} {value}: must be at least 1")
    if args.cores is not None and args.cores < 1:
        fail(f"--cores {args.cores}: must be at least 1")
    if args.time_request is not None and not args.time_request > 0:
        fail(f"--time-request {args.time_request}: must be a positive number of seconds")
    try:
        import hyperqueue  # noqa: F401
    except ImportError:
        fail("the hyperqueue Python package is missing: python3 -m pip install hyperqueue")

    binary = program(args.bin)
    out = str(Path(args.out).resolve())
    prepare = ["--prepare"] + (["--retry-failed"] if args.retry_failed else [])
    code = sweep(binary, [args.sweep, "--out", out, *prepare])
    if code != 0:
        sys.exit(code)
    with open(os.path.join(out, "pending.txt")) as f:
        folders = [str(Path(line.strip()).resolve()) for line in f if line.strip()]

    elapsed, failed = 0.0, 0
    if folders:
        from hyperqueue import Client, LocalCluster
        from hyperqueue.cluster import WorkerConfig

        if args.local_cluster:
            with tempfile.TemporaryDirectory(prefix="hq-server-") as server_dir:
                # The embedded cluster makes its own folder (hq-lc-*) in the temporary folder
                # and leaves it; pointing TMPDIR into the server folder gets it removed with it.
                os.environ["TMPDIR"] = server_dir
                with LocalCluster(server_dir=server_dir) as cluster:
                    for _ in range(args.workers):
                        cluster.start_worker(WorkerConfig(cores=args.cores))
                    elapsed, failed = submit(cluster.client(), binary, folders,
                                             args.cpus_per_task, args.time_request)
        else:
            try:
                client = Client(args.server_dir)
            except RuntimeError as e:
                where = args.server_dir or os.environ.get("HQ_SERVER_DIR") or "~/.hq-server"
                first = str(e).splitlines()[0] if str(e) else repr(e)
                fail(f"no HyperQueue server found in {where} ({first}): start one with "
                     "`hq server start &` (and workers), pass --server-dir, or use --local-cluster")
            elapsed, failed = submit(client, binary, folders, args.cpus_per_task,
                                     args.time_request)
    times = task_times(folders)
    report = {
        "tasks": len(folders),
        "failed_tasks": failed,
        "submit_to_done_s": elapsed,
        "task_run_time_sum_s": sum(times),
        "task_run_time_mean_s": sum(times) / len(times) if times else None,
    }
    with open(os.path.join(out, "hq_timings.json.tmp"), "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    os.replace(os.path.join(out, "hq_timings.json.tmp"), os.path.join(out, "hq_timings.json"))
    print(f"HyperQueue: {len(folders)} tasks ({failed} failed) in {elapsed:.2f} s", file=sys.stderr)
    sys.exit(sweep(binary, [args.sweep, "--out", out, "--collect"]))


if __name__ == "__main__":
    main()
