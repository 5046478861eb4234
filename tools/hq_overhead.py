#!/usr/bin/env python3
"""Measures HyperQueue's per-task overhead on this machine.

    python3 tools/hq_overhead.py [--tasks N] [--out FILE.json]

Starts a local HyperQueue cluster (server and one worker of ONE core, so that tasks run one
after another), submits N tasks that each print the time they started (`date +%s.%N`), and
compares the spacing of the starts with the time the same command takes when this script
runs it N times itself in sequence (fork, exec, wait). The difference is what HQ adds per
task: scheduling, the worker's process start-up and bookkeeping. Also reports the wall time
from submission to the end of the wait, which includes the client's polling.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

COMMAND = ["sh", "-c", "date +%s.%N"]


def baseline(n):
    """Seconds per run of COMMAND, run n times in sequence by this process."""
    start = time.monotonic()
    for _ in range(n):
        subprocess.run(COMMAND, stdout=subprocess.DEVNULL, check=True)
    return (time.monotonic() - start) / n


def on_hyperqueue(n, work):
    from hyperqueue import Job, LocalCluster
    from hyperqueue.cluster import WorkerConfig

    with LocalCluster(server_dir=os.path.join(work, "server")) as cluster:
        cluster.start_worker(WorkerConfig(cores=1))
        client = cluster.client()
        job = Job(max_fails=None)
        outputs = []
        for i in range(n):
            path = os.path.join(work, f"task{i}.out")
            outputs.append(path)
            job.program(COMMAND, stdout=path, stderr=None)
        submitted_at = time.time()
        started = time.monotonic()
        submitted = client.submit(job)
        ok = client.wait_for_jobs([submitted], raise_on_error=False)
        waited = time.monotonic() - started
    if not ok:
        raise SystemExit("error: some HyperQueue tasks failed")
    starts = sorted(float(open(p).read().strip()) for p in outputs)
    return submitted_at, starts, waited


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", type=int, default=200, help="tasks (default 200)")
    p.add_argument("--out", help="write the numbers to this JSON file too")
    args = p.parse_args()
    if args.tasks < 2:
        raise SystemExit(f"error: --tasks {args.tasks}: need at least 2")
    with tempfile.TemporaryDirectory(prefix="hq-overhead-") as work:
        submitted_at, starts, waited = on_hyperqueue(args.tasks, work)
    own = baseline(args.tasks)
    spacing = (starts[-1] - starts[0]) / (len(starts) - 1)
    report = {
        "tasks": args.tasks,
        "worker_cores": 1,
        "first_task_start_after_submit_s": starts[0] - submitted_at,
        "task_start_spacing_s": spacing,
        "same_command_run_in_sequence_s": own,
        "overhead_per_task_s": spacing - own,
        "submit_to_wait_end_s": waited,
        "submit_to_wait_end_per_task_s": waited / args.tasks,
    }
    text = json.dumps(report, indent=2)
    print(text)
    if args.out:
        with open(args.out + ".tmp", "w") as f:
            f.write(text + "\n")
        os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    sys.exit(main())
