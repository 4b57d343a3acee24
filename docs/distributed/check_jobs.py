#!/usr/bin/env python3
"""Run the job definitions of docs/distributed.md on this machine, without a scheduler, and
check that each one's merge is byte-identical to a whole `fiberlut bake` of the same manifest.

* Slurm: slurm-bake.sbatch once per array index (SLURM_ARRAY_TASK_ID = 0..N-1, as sbatch sets
  it), then slurm-merge.sbatch;
* Kubernetes: the container commands of k8s-bake-job.yaml (JOB_COMPLETION_INDEX = 0..N-1, N from
  `completions`) and k8s-merge-job.yaml, with the volume's /work mapped to a scratch folder;
* GitHub Actions: the `run:` steps of github-matrix.yml per matrix leg, then the merge job's,
  artifacts passed by copying.

    cargo build --release --bin fiberlut
    python3 docs/distributed/check_jobs.py [MANIFEST]      # default luts/default.toml
"""
import concurrent.futures
import filecmp
import os
import re
import shutil
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
BIN = os.path.join(TARGET, "release", "fiberlut")


def sh(cmd, env=None, cwd=None):
    e = dict(os.environ)
    e.update(env or {})
    subprocess.run(cmd, env=e, cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def sh_all(jobs):
    """Run (cmd, env) jobs, as many at a time as there are CPUs (the shards are independent)."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for f in [pool.submit(sh, cmd, env) for cmd, env in jobs]:
            f.result()


def same(a, b, what):
    names = sorted(os.listdir(a))
    if names != sorted(os.listdir(b)):
        sys.exit(f"{what}: files {sorted(os.listdir(b))} differ from {names}")
    _, bad, err = filecmp.cmpfiles(a, b, names, shallow=False)
    if bad or err:
        sys.exit(f"{what}: {bad + err} differ from the whole bake")
    print(f"{what}: {len(names)} files byte-identical to the whole bake")


def slurm(manifest, whole, w):
    n = int(re.search(r"^N=(\d+)", open(os.path.join(HERE, "slurm-bake.sbatch")).read(), re.M)[1])
    env = {"FIBERLUT": BIN, "MANIFEST": manifest, "SHARDS": os.path.join(w, "shards"),
           "OUT": os.path.join(w, "out"), "SLURM_CPUS_PER_TASK": "1"}
    sh_all([(["bash", os.path.join(HERE, "slurm-bake.sbatch")], {**env, "SLURM_ARRAY_TASK_ID": str(i)})
            for i in range(n)])
    sh(["bash", os.path.join(HERE, "slurm-merge.sbatch")], env)
    same(whole, env["OUT"], f"Slurm array (N = {n})")


def k8s(manifest, whole, w):
    docs = list(yaml.safe_load_all(open(os.path.join(HERE, "k8s-bake-job.yaml"))))
    job = next(d for d in docs if d["kind"] == "Job")
    assert job["spec"]["completionMode"] == "Indexed"
    n = job["spec"]["completions"]
    work = os.path.join(w, "work")
    os.makedirs(work)
    shutil.copy(manifest, os.path.join(work, "scene.toml"))
    fix = lambda c: c.replace("/work", work).replace("exec fiberlut", f"exec {BIN}")
    bake = fix(job["spec"]["template"]["spec"]["containers"][0]["command"][2])
    sh_all([(["sh", "-c", bake], {"JOB_COMPLETION_INDEX": str(i), "RAYON_NUM_THREADS": "1"})
            for i in range(n)])
    merge = yaml.safe_load(open(os.path.join(HERE, "k8s-merge-job.yaml")))
    sh(["sh", "-c", fix(merge["spec"]["template"]["spec"]["containers"][0]["command"][2])])
    same(whole, os.path.join(work, "out"), f"Kubernetes Indexed Job (completions = {n})")


def github(manifest, whole, w):
    wf = yaml.safe_load(open(os.path.join(HERE, "github-matrix.yml")))
    env = {k: str(v) for k, v in wf["env"].items()}
    env["MANIFEST"] = manifest
    legs = wf["jobs"]["shard"]["strategy"]["matrix"]["index"]
    assert len(legs) == int(env["N"])

    def runs(steps, subs, cwd):
        for st in steps:
            if "run" in st and not st["run"].startswith("cargo build"):
                cmd = st["run"]
                for k, v in subs.items():
                    cmd = cmd.replace("${{ " + k + " }}", v)
                cmd = cmd.replace("target/release/fiberlut", BIN)
                sh(["bash", "-c", cmd], {**env, "RAYON_NUM_THREADS": "1"}, cwd)

    artifacts = os.path.join(w, "artifacts")
    os.makedirs(artifacts)
    for i in legs:
        leg = os.path.join(w, f"leg{i}")
        os.makedirs(leg)
        runs(wf["jobs"]["shard"]["steps"], {"matrix.index": str(i), "env.N": env["N"]}, leg)
        for f in os.listdir(os.path.join(leg, "shards")):
            shutil.copy(os.path.join(leg, "shards", f), artifacts)
    m = os.path.join(w, "merge")
    shutil.copytree(artifacts, os.path.join(m, "shards"))
    runs(wf["jobs"]["merge"]["steps"], {}, m)
    same(whole, os.path.join(m, "tables"), f"GitHub Actions matrix (N = {env['N']})")


def main():
    manifest = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "luts", "default.toml"))
    with tempfile.TemporaryDirectory() as w:
        whole = os.path.join(w, "whole")
        sh([BIN, "bake", manifest, "--out", whole])
        for f in (slurm, k8s, github):
            d = os.path.join(w, f.__name__)
            os.makedirs(d)
            f(manifest, whole, d)


if __name__ == "__main__":
    main()
