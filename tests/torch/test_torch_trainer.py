#!/usr/bin/env python3
"""The CTest tests torch:parity, torch:init and torch:ddp (tests/CMakeLists.txt).

  parity  From the same initial weights, batches, prior samples and learning
          rates, 10 steps of the Eigen trainer (saae_torch_replay) and of
          pytorch/train.py --replay give the same losses within 1e-4
          relative, for seq2seq, saae and csaae.
  init    A model `saae train` wrote continues in train.py --init: with no
          step the weights come back bit for bit and the label latents and
          principal axes the Python side fits from them agree with the Eigen
          trainer's; with steps, training starts from the trained weights
          (a lower first loss than a fresh start) and the step count adds
          up; seq2seq and saae files carry their kinds' latents and load in
          saae generate; a csaae with a label-aware discriminator
          round-trips.
  ddp     Two processes on the CPU (gloo) for 50 steps, started by
          torch.distributed.run, write a model file that saae generate and
          saae eval accept, whose test reconstruction beats the mean pose.

Exits 77 (CTest's skip) when this interpreter has no torch.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TRAIN = os.path.join(ROOT, "pytorch", "train.py")
SKIP = 77

try:
    import numpy as np
    import torch  # noqa: F401
except ImportError as e:
    print(f"SKIP: {sys.executable} cannot import torch/numpy ({e}); scripts/install-deps --peer installs "
          "python3-torch, which Debian's /usr/bin/python3 sees (configure with -DSAAE_TORCH_PYTHON=... "
          "to pick another interpreter)")
    sys.exit(SKIP)

sys.path.insert(0, os.path.join(ROOT, "pytorch"))
import st_io  # noqa: E402


def run(cmd, stdout_only=False, **kw):
    """Runs cmd, shows its output, fails on a non-zero exit; returns stdout
    (and stderr, unless stdout_only)."""
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=None if stdout_only else subprocess.STDOUT, text=True,
                       **kw)
    print(p.stdout, end="", flush=True)
    if p.returncode != 0:
        raise SystemExit(f"FAIL: exit code {p.returncode} from {cmd[0]}")
    return p.stdout


def check(cond, what):
    if not cond:
        raise SystemExit(f"FAIL: {what}")
    print(f"ok: {what}", flush=True)


def export(a, name="w.safetensors"):
    path = os.path.join(a.work, name)
    run([a.saae, "export-windows", "--data", "demo", "-o", path, "--window", "16", "--quiet"])
    return path


def train_py(args):
    return run([sys.executable, TRAIN, "--threads", "1", *args])


def test_parity(a):
    w = export(a)
    for kind in ("seq2seq", "saae", "csaae"):
        r = os.path.join(a.work, f"replay-{kind}.safetensors")
        run([a.replay_writer, "--windows", w, "--model", kind, "--steps", "10", "--out", r])
        out = train_py(["--replay", r, "--tol", "1e-4"])
        check(f"10 steps of {kind}" in out and "within" in out, f"{kind}: torch and Eigen losses within 1e-4")
    # The earlier default csaae's encoder (last frame first) and decoder (a clock).
    r = os.path.join(a.work, "replay-csaae-clocked.safetensors")
    run([a.replay_writer, "--windows", w, "--model", "csaae", "--steps", "10", "--out", r, "--clocked", "1"])
    out = train_py(["--replay", r, "--tol", "1e-4"])
    check("10 steps of csaae" in out and "within" in out,
          "csaae, reversed encoder and decoder clock: torch and Eigen losses within 1e-4")
    # The default csaae's encoder (both ways) and decoder (a clock).
    r = os.path.join(a.work, "replay-csaae-bidirectional.safetensors")
    run([a.replay_writer, "--windows", w, "--model", "csaae", "--steps", "10", "--out", r, "--clocked", "2"])
    out = train_py(["--replay", r, "--tol", "1e-4"])
    check("10 steps of csaae" in out and "within" in out,
          "csaae, bidirectional encoder and decoder clock: torch and Eigen losses within 1e-4")
    # The same with the velocity term, then the amplitude term, in the
    # reconstruction loss, then both at once (as the README pairs them).
    for name, terms in (("velocity", ["--velocity-loss", "10"]), ("amplitude", ["--amplitude-loss", "4"]),
                        ("both", ["--velocity-loss", "1", "--amplitude-loss", "1"])):
        r = os.path.join(a.work, f"replay-csaae-{name}.safetensors")
        run([a.replay_writer, "--windows", w, "--model", "csaae", "--steps", "10", "--out", r, "--clocked", "2"]
            + terms)
        out = train_py(["--replay", r, "--tol", "1e-4"])
        check("10 steps of csaae" in out and "within" in out,
              f"csaae with {' '.join(terms)}: torch and Eigen losses within 1e-4")


def test_init(a):
    w = export(a)
    s = os.path.join(a.work, "eigen.safetensors")
    run([a.saae, "train", "--data", "demo", "--model", "csaae", "--config", "tiny", "--epochs", "1",
         "--min-steps", "30", "--threads", "1", "--out", s])
    meta_s, ten_s = st_io.read(s)
    steps_s = json.loads(meta_s["training"])["steps"]

    s0 = os.path.join(a.work, "again.safetensors")
    train_py(["--windows", w, "--init", s, "--steps", "0", "--out", s0])
    meta_0, ten_0 = st_io.read(s0)
    # The detail noise (saae detail) is the Eigen side's alone: train.py writes none.
    check("detail.ar" in ten_s and "detail.ar" not in ten_0, "saae train fits the detail, train.py leaves it out")
    weights = [k for k in ten_s if not k.startswith(("latent.", "norm.", "detail."))]
    check(len(weights) == 20 and all(np.array_equal(ten_s[k], ten_0[k]) for k in weights + ["norm.mean", "norm.std"]),
          "train.py --init with no step writes saae train's weights and statistics bit for bit")
    check(json.loads(meta_0["training"])["steps"] == steps_s, "the step count carries over")
    for k in ("activities", "emotions", "skeleton", "frame_time", "feature_layout"):
        check(meta_0[k] == meta_s[k], f"metadata {k} is the Eigen trainer's")
    # Files from before the label-aware discriminator have no disc_labels key.
    cfg_0, cfg_s = json.loads(meta_0["config"]), json.loads(meta_s["config"])
    cfg_s.setdefault("disc_labels", False)
    check(cfg_0 == cfg_s, "metadata config is the Eigen trainer's")
    # The codes come from the same weights and the same training windows, so
    # the fits agree but for float32 rounding in the two encoders.
    for k in ("latent.label_mean", "latent.label_std", "latent.pca_var", "latent.pca_mean"):
        diff = float(np.max(np.abs(ten_0[k] - ten_s[k])))
        check(diff < 1e-3 * max(1.0, float(np.max(np.abs(ten_s[k])))), f"{k} agrees with saae train's ({diff:.2e})")
    check(np.array_equal(ten_0["latent.label_count"], ten_s["latent.label_count"]), "latent.label_count is the same")
    axes = np.abs(np.sum(ten_0["latent.pca_axes"][:3] * ten_s["latent.pca_axes"][:3], axis=1))
    check(np.all(axes > 0.99), f"the first principal axes agree ({axes})")

    s20 = os.path.join(a.work, "continued.safetensors")
    fresh = os.path.join(a.work, "fresh.safetensors")
    train_py(["--windows", w, "--init", s, "--steps", "20", "--out", s20])
    train_py(["--windows", w, "--model", "csaae", "--config", "tiny", "--steps", "20", "--out", fresh])
    meta_20, _ = st_io.read(s20)
    check(json.loads(meta_20["training"])["steps"] == steps_s + 20, "20 more steps are counted")

    def first_rec(path):
        rows = [l.split(",") for l in open(path[:-len(".safetensors")] + ".csv").read().splitlines()[1:]]
        return float(next(r for r in rows if r[0] == "step")[3])

    check(first_rec(s20) < 0.8 * first_rec(fresh),
          f"the continued run starts from trained weights (first L_rec {first_rec(s20):.4f} against "
          f"{first_rec(fresh):.4f} fresh)")
    bvh = os.path.join(a.work, "clip.bvh")
    acts, emos = json.loads(meta_20["activities"]), json.loads(meta_20["emotions"])
    run([a.saae, "generate", s20, "--activity", acts[0], "--emotion", emos[-1], "-o", bvh])
    check(os.path.getsize(bvh) > 1000, "saae generate reads the continued model")

    # The other kinds' files load too: seq2seq samples from its fitted Gaussian.
    for kind in ("seq2seq", "saae"):
        m = os.path.join(a.work, f"{kind}.safetensors")
        train_py(["--windows", w, "--model", kind, "--config", "tiny", "--steps", "5", "--out", m])
        meta_k, ten_k = st_io.read(m)
        check(("latent.gauss_chol" in ten_k) == (kind == "seq2seq") and "latent.label_mean" not in ten_k,
              f"{kind}: the latents its kind uses")
        run([a.saae, "generate", m, "-o", os.path.join(a.work, f"{kind}.bvh")])

    dl = os.path.join(a.work, "disc-labels.safetensors")
    dl2 = os.path.join(a.work, "disc-labels-2.safetensors")
    train_py(["--windows", w, "--model", "csaae", "--config", "tiny", "--disc-labels", "on", "--steps", "5", "--out", dl])
    meta_dl, ten_dl = st_io.read(dl)
    cfg = json.loads(meta_dl["config"])
    check(cfg.get("disc_labels") is True and ten_dl["disc.0.weight"].shape == (256, cfg["Z"] + cfg["A"] + cfg["E"]),
          "--disc-labels: config disc_labels and disc.0.weight of (W, Z + C)")
    train_py(["--windows", w, "--init", dl, "--steps", "5", "--out", dl2])
    meta_dl2, ten_dl2 = st_io.read(dl2)
    check(json.loads(meta_dl2["config"]).get("disc_labels") is True and
          ten_dl2["disc.0.weight"].shape == ten_dl["disc.0.weight"].shape and
          json.loads(meta_dl2["training"])["steps"] == 10, "a label-aware discriminator continues in --init")


def test_ddp(a):
    w = export(a)
    m = os.path.join(a.work, "ddp.safetensors")
    # Debian's torch 1.13 launcher crashes at its defaults under Python 3.11
    # (--redirects 0 --tee 0: Std.from_str("0") returns None after 3.11's
    # Flag-enum change); --redirects 1 --tee 1 avoid that path.
    out = run([sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2",
               "--redirects", "1", "--tee", "1", TRAIN, "--windows", w, "--model", "csaae", "--config", "tiny",
               "--steps", "50", "--threads", "1", "--device", "cpu", "--out", m],
              env={**os.environ, "OMP_NUM_THREADS": "1"})
    check("B 8 x 2 processes" in out and "(gloo)" in out, "two processes under DistributedDataParallel with gloo")
    check("the 2 processes' weights are identical after 50 steps" in out, "the replicas stayed identical")
    check(re.search(r"epoch \d+/\d+  step 50/50  L_rec \d+\.\d{4}  L_D \d+\.\d{4}  L_G \d+\.\d{4}  acc \d\.\d\d  "
                    r"\d+\.\d steps/s  ETA \S+", out) is not None, "progress lines as saae train prints them")
    meta, _ = st_io.read(m)
    check(json.loads(meta["training"])["steps"] == 50, "50 steps")
    acts, emos = json.loads(meta["activities"]), json.loads(meta["emotions"])
    bvh = os.path.join(a.work, "clip.bvh")
    run([a.saae, "generate", m, "--activity", acts[1], "--emotion", emos[0], "--seconds", "2", "-o", bvh])
    check(os.path.getsize(bvh) > 1000, "saae generate accepts the model")
    ev = run([a.saae, "eval", m, "--data", "demo", "--json", "--n-gen", "200", "--n-metric", "50", "--seeds", "2",
              "--evaluator-epochs", "1", "--latent", "label", "--threads", "1",
              "--evaluator", os.path.join(a.work, "evaluator.safetensors")], stdout_only=True)
    report = json.loads(ev)
    r = report["models"][0]
    check(r["recon_mse"] < r["recon_mse_mean_pose"],
          f"test reconstruction {r['recon_mse']:.4f} beats the mean pose's {r['recon_mse_mean_pose']:.4f}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("test", choices=["parity", "init", "ddp"])
    p.add_argument("--saae", required=True)
    p.add_argument("--replay-writer", required=True)
    p.add_argument("--work", required=True)
    a = p.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    {"parity": test_parity, "init": test_init, "ddp": test_ddp}[a.test](a)
    print(f"PASS: torch:{a.test}")


if __name__ == "__main__":
    main()
