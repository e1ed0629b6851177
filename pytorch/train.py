#!/usr/bin/env python3
"""Train the studio's models on GPUs (or many CPUs) with PyTorch, and write a
model file that `saae` and the studio open as one of their own.

    saae export-windows --data DIR -o W.safetensors
    python3 -m torch.distributed.run --standalone --nproc_per_node 8 \\
        pytorch/train.py --windows W.safetensors --model csaae --steps 20000 --out MODEL.safetensors

Each process trains on its own share of every global batch (--batch windows
per process) under torch.nn.parallel.DistributedDataParallel, which averages
the gradients; nccl where GPUs are, gloo on the CPU. Run without the
launcher, it trains in one process. The windows, their normalisation, split
and the model file's metadata all come from the windows file
(core/model/window_export.h), so no feature code is written here; the model
and its step are the Eigen trainer's (see saae_torch.py), which
`--replay` checks step for step.

The file written has the Eigen trainer's tensor names, metadata and
checksum, the training codes' principal axes, the Seq2Seq sampling Gaussian
(seq2seq) and the label latents (csaae). `--init MODEL` continues from a
model file (from `saae train` or from here): weights, configuration and
step count carry over; the Adam moments start afresh, since model files do
not hold them.
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np
import torch
import torch.distributed as dist

import saae_torch as st_model
import st_io

SPLITS = ("train", "val", "test")


def say(msg):
    print(f"train.py: {msg}", file=sys.stderr, flush=True)


# ---- windows ------------------------------------------------------------------

class Windows:
    """A windows file, its frames mapped from disk (never read whole)."""

    def __init__(self, path):
        meta, arrays = st_io.read(path, mmap=True, verify=False)
        if meta.get("format") != "saae-windows":
            raise ValueError(f"{path}: not a windows file (saae export-windows writes them)")
        if meta.get("format_version") != "1":
            raise ValueError(f"{path}: windows format version {meta.get('format_version')}; this script reads 1")
        self.path, self.meta = path, meta
        self.T, self.D = int(meta["window"]), int(meta["D"])
        self.activities, self.emotions = json.loads(meta["activities"]), json.loads(meta["emotions"])
        self.norm_mean, self.norm_std = np.array(arrays["norm.mean"]), np.array(arrays["norm.std"])
        self.sets = {}
        for s in SPLITS:
            self.sets[s] = {"frames": arrays[f"{s}.frames"], "start": np.array(arrays[f"{s}.start"]),
                            "activity": np.array(arrays[f"{s}.activity"]),
                            "emotion": np.array(arrays[f"{s}.emotion"])}
            f = self.sets[s]
            if f["frames"].ndim != 2 or f["frames"].shape[1] != self.D:
                raise ValueError(f"{path}: {s}.frames is not (F, {self.D})")
            if len(f["start"]) and (f["start"].min() < 0 or f["start"].max() + self.T > f["frames"].shape[0]):
                raise ValueError(f"{path}: a {s} window runs past its frames")

    def count(self, split):
        return len(self.sets[split]["start"])

    def batch(self, split, idx, cfg, device):
        """x (B,T,D) and c (B,C) of windows idx, and their labels."""
        s = self.sets[split]
        rows = s["start"][idx][:, None] + np.arange(self.T)[None, :]
        x = torch.from_numpy(np.ascontiguousarray(s["frames"][rows], dtype=np.float32))
        act = torch.from_numpy(s["activity"][idx].astype(np.int64))
        emo = torch.from_numpy(s["emotion"][idx].astype(np.int64))
        C = st_model.condition_width(cfg)
        c = torch.zeros(len(idx), C)
        if C:
            c[torch.arange(len(idx)), act] = 1.0
            c[torch.arange(len(idx)), cfg["A"] + emo] = 1.0
        return x.to(device), c.to(device), act, emo


# ---- model files ------------------------------------------------------------------

def loss_weight(text):
    """--velocity-loss, --amplitude-loss: a weight from 0 to 100, as saae train takes it."""
    w = float(text)
    if not 0.0 <= w <= 100.0:
        raise argparse.ArgumentTypeError(f"{text} is not a weight from 0 to 100")
    return w


def config_json(cfg):
    """The config metadata as the Eigen side writes it (keys sorted, disc_labels always,
    reverse_encoder, bidirectional_encoder, decoder_clock, velocity_loss and amplitude_loss only when set)."""
    keys = ["kind", "B", "T", "D", "H", "Z", "A", "E", "disc_width", "prior"]
    out = {k: cfg[k] for k in keys}
    out["disc_labels"] = bool(cfg.get("disc_labels")) and cfg["kind"] == "csaae"
    if cfg.get("reverse_encoder"):
        out["reverse_encoder"] = True
    if cfg.get("bidirectional_encoder"):
        out["bidirectional_encoder"] = True
    if int(cfg.get("decoder_clock", 0)) > 0:
        out["decoder_clock"] = int(cfg["decoder_clock"])
    if float(cfg.get("velocity_loss", 0.0)) > 0:
        out["velocity_loss"] = float(cfg["velocity_loss"])
    if float(cfg.get("amplitude_loss", 0.0)) > 0:
        out["amplitude_loss"] = float(cfg["amplitude_loss"])
    return json.dumps(out, sort_keys=True, separators=(",", ":"))


def read_model(path):
    meta, arrays = st_io.read(path, mmap=False, verify=True)
    if meta.get("format") != "saae-model":
        raise ValueError(f"{path}: not a SAAE model file")
    cfg = json.loads(meta["config"])
    cfg["disc_labels"] = bool(cfg.get("disc_labels", False))
    cfg["reverse_encoder"] = bool(cfg.get("reverse_encoder", False))
    cfg["bidirectional_encoder"] = bool(cfg.get("bidirectional_encoder", False))
    cfg["decoder_clock"] = int(cfg.get("decoder_clock", 0))
    cfg["velocity_loss"] = float(cfg.get("velocity_loss", 0.0))
    cfg["amplitude_loss"] = float(cfg.get("amplitude_loss", 0.0))
    return meta, arrays, cfg


def fit_codes(stats, cfg):
    """The model file's latent tensors from the training codes' sums
    (float64, summed over processes): principal axes, the Seq2Seq Gaussian,
    the csaae label latents; as core/model (fit_latent_pca, fit_gaussian,
    fit_label_latents) fit them from the codes themselves."""
    n, s, ss = stats["n"], stats["sum"], stats["outer"]
    Z = cfg["Z"]
    mean = s / n
    cov = (ss - n * np.outer(mean, mean)) / max(1.0, n - 1)
    out = {}
    w, v = np.linalg.eigh(cov)
    order = np.argsort(w)[::-1]
    axes = v[:, order].T.copy()
    for k in range(Z):  # a fixed sign: largest component positive
        if axes[k, np.argmax(np.abs(axes[k]))] < 0:
            axes[k] = -axes[k]
    out["latent.pca_mean"], out["latent.pca_axes"] = mean, axes
    out["latent.pca_var"] = np.maximum(w[order], 0.0)
    if cfg["kind"] == "seq2seq":
        if n < 2:
            raise ValueError("a Seq2Seq model needs at least 2 training windows to fit its Gaussian")
        g = cov + 1e-6 * np.eye(Z)  # fit_gaussian keeps the factorisation defined this way
        out["latent.gauss_mean"], out["latent.gauss_chol"] = mean, np.linalg.cholesky(g)
    if cfg["kind"] == "csaae" and n >= 2:
        A, E = cfg["A"], cfg["E"]
        pn, ps, pss = stats["pair_n"], stats["pair_sum"], stats["pair_sq"]
        act_n, emo_n = pn.reshape(A, E).sum(1), pn.reshape(A, E).sum(0)
        act_s, emo_s = ps.reshape(A, E, Z).sum(1), ps.reshape(A, E, Z).sum(0)
        lm = np.zeros((A * E, Z))
        for a in range(A):
            for e in range(E):
                p = a * E + e
                if pn[p] >= 2:
                    lm[p] = ps[p] / pn[p]
                    continue
                m = mean.copy()  # too few codes of its own: the activity's and emotion's shifts added
                if act_n[a] > 0:
                    m += act_s[a] / act_n[a] - mean
                if emo_n[e] > 0:
                    m += emo_s[e] / emo_n[e] - mean
                lm[p] = m
        full = pn >= 2
        sq = (pss[full] - pn[full, None] * lm[full] ** 2).sum(0)
        dof = pn[full].sum() - full.sum()
        if dof < 1:
            sq, dof = np.diag(ss) - n * mean ** 2, n - 1
        out["latent.label_mean"] = lm
        out["latent.label_std"] = np.maximum(np.sqrt(np.maximum(sq, 0.0) / dof), 1e-4)
        out["latent.label_count"] = pn.astype(np.float64)
    return out


def write_model(path, model, cfg, win, latents, training):
    tensors = {k: v.detach().cpu().numpy() for k, v in model.state_dict().items()}
    tensors["norm.mean"], tensors["norm.std"] = win.norm_mean, win.norm_std
    tensors.update(latents)
    meta = {k: win.meta[k] for k in ("activities", "emotions", "skeleton", "frame_time", "feature_layout")}
    meta.update({"format": "saae-model", "format_version": "1", "model_kind": cfg["kind"],
                 "config": config_json(cfg), "training": json.dumps(training, separators=(",", ":"))})
    st_io.write(path, tensors, meta)


def loss_history_csv(steps, epochs):
    """core/model/trainer.cpp's loss_history_csv: step rows, each epoch's row after its last step."""
    lines = ["kind,epoch,step,L_rec,L_D,L_G,disc_acc,val_L_rec"]
    ei = 0
    for s in steps:
        while ei < len(epochs) and epochs[ei][1] < s[1]:
            lines.append("epoch,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g" % epochs[ei])
            ei += 1
        lines.append("step,%d,%d,%.9g,%.9g,%.9g,%.9g," % s)
    lines += ["epoch,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g" % e for e in epochs[ei:]]
    return "\n".join(lines) + "\n"


def clock_text(seconds):
    if not (0 <= seconds <= 1e7):
        return "--:--"
    s = int(seconds + 0.5)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def progress_line(epoch, epochs, step, total, last, rate):
    """The line `saae train` prints after each epoch (app/cli/cmd_train.cpp)."""
    eta = (total - step) / rate if rate > 0 else -1
    return ("epoch %d/%d  step %d/%d  L_rec %.4f  L_D %.4f  L_G %.4f  acc %.2f  %.1f steps/s  ETA %s"
            % (epoch, epochs, step, total, last[0], last[1], last[2], last[3], rate, clock_text(eta)))


# ---- replay: the Eigen trainer's steps, here ------------------------------------------

def replay(args):
    """Runs the steps a replay file recorded (tests/torch/write_replay.cpp):
    the same initial weights, batches, prior samples and learning rates, and
    compares the losses with the Eigen trainer's."""
    meta, arrays = st_io.read(args.replay, verify=True)
    cfg = json.loads(meta["config"])
    cfg["disc_labels"] = False
    sched = json.loads(meta["schedule"])
    torch.manual_seed(0)
    model = st_model.Saae(cfg)
    model.load_state_dict({k: torch.from_numpy(arrays[k].copy()) for k in model.state_dict()})
    opts = st_model.make_optimizers(model, sched["lr"])
    worst = 0.0
    K = arrays["replay.lr"].shape[0]
    for k in range(K):
        lr = st_model.scheduled_lr(sched["name"], sched["lr"], k, sched["total"], sched["warmup"], sched["floor"])
        if abs(lr - float(arrays["replay.lr"][k])) > 1e-7 * lr:
            say(f"step {k + 1}: learning rate {lr!r} here, {float(arrays['replay.lr'][k])!r} in the Eigen run")
            return 1
        st_model.set_lr(opts, lr)
        x, c, z = (torch.from_numpy(arrays[f"replay.{n}"][k].copy()) for n in ("x", "c", "z_real"))
        out = st_model.train_step(model, model, opts, x, c, z)
        here = [float(out[n]) for n in ("L_rec", "L_D", "L_G")]
        there = [float(v) for v in arrays["replay.losses"][k][:3]]
        rel = [abs(a - b) / max(abs(b), 1e-12) for a, b in zip(here, there)]
        if cfg["kind"] == "seq2seq":
            rel = rel[:1]
        worst = max(worst, *rel)
        print("step %2d  lr %.6g  L_rec %.6f / %.6f  L_D %.6f / %.6f  L_G %.6f / %.6f  max rel %.2e"
              % (k + 1, lr, here[0], there[0], here[1], there[1], here[2], there[2], max(rel)))
    ok = worst <= args.tol
    print(f"{K} steps of {cfg['kind']}: largest relative loss difference torch/Eigen {worst:.3e} "
          f"({'within' if ok else 'ABOVE'} {args.tol:g})")
    return 0 if ok else 1


# ---- training -------------------------------------------------------------------

def reduce_sum(t, world):
    if world > 1:
        dist.all_reduce(t, op=dist.ReduceOp.SUM)
    return t


def code_stats(model, win, cfg, rank, world, device, batch):
    """Sums over this process's share of the training windows' codes, in float64, summed over processes."""
    Z, A, E = cfg["Z"], cfg["A"], cfg["E"]
    P = max(1, A) * max(1, E)
    n, s, ss = torch.zeros((), dtype=torch.float64), torch.zeros(Z, dtype=torch.float64), torch.zeros(Z, Z, dtype=torch.float64)
    pn, ps, pss = torch.zeros(P, dtype=torch.float64), torch.zeros(P, Z, dtype=torch.float64), torch.zeros(P, Z, dtype=torch.float64)
    idx_all = np.arange(rank, win.count("train"), world)
    with torch.no_grad():
        for i in range(0, len(idx_all), batch):
            idx = idx_all[i:i + batch]
            x, c, act, emo = win.batch("train", idx, cfg, device)
            z = model.encode(x, c).double().cpu()
            n += len(idx)
            s += z.sum(0)
            ss += z.T @ z
            pair = act * max(1, E) + emo
            pn.index_add_(0, pair, torch.ones(len(idx), dtype=torch.float64))
            ps.index_add_(0, pair, z)
            pss.index_add_(0, pair, z * z)
    packed = torch.cat([n.reshape(1), s, ss.reshape(-1), pn, ps.reshape(-1), pss.reshape(-1)])
    if world > 1:
        packed = packed.to(device)
        dist.all_reduce(packed, op=dist.ReduceOp.SUM)
        packed = packed.cpu()
    p = packed.numpy()
    o = 0
    out = {}
    for name, size, shape in (("n", 1, ()), ("sum", Z, (Z,)), ("outer", Z * Z, (Z, Z)), ("pair_n", P, (P,)),
                              ("pair_sum", P * Z, (P, Z)), ("pair_sq", P * Z, (P, Z))):
        out[name] = p[o:o + size].reshape(shape) if shape else float(p[o])
        o += size
    return out


def val_loss(model, win, cfg, rank, world, device, batch):
    idx_all = np.arange(rank, win.count("val"), world)
    tot = torch.zeros(2, dtype=torch.float64, device=device)
    with torch.no_grad():
        for i in range(0, len(idx_all), batch):
            idx = idx_all[i:i + batch]
            x, c, _, _ = win.batch("val", idx, cfg, device)
            y = model.decode(model.encode(x, c), c, x.shape[1])
            tot[0] += ((y - x) ** 2).mean(dim=(1, 2)).double().sum()
            tot[1] += len(idx)
    reduce_sum(tot, world)
    return float(tot[0] / tot[1]) if tot[1] > 0 else -1.0


def small_corpus(windows):
    """saae train's small_corpus (core/model/trainer.h): the default 50 epochs
    of batches of 32 come to fewer than the default 640 steps. The default
    network is then 128 wide, trains at least 1920 steps and has the velocity
    and amplitude terms in its loss, each at 1."""
    return -(-windows // 32) * 50 < 640


def size_to_data(args, windows):
    """saae train's default_run: --hidden, --min-steps, --lr-full-steps,
    --velocity-loss and --amplitude-loss not given take the sized defaults
    (128, 1920, 1920, 1 and 1 on a small corpus with --config default; the
    preset's width, 640, 640 and the reference loss otherwise)."""
    small = args.config == "default" and args.init is None and small_corpus(windows)
    if small and not args.hidden:
        args.hidden = 128
    if args.min_steps is None:
        args.min_steps = 1920 if small else 640
    if args.lr_full_steps is None:
        args.lr_full_steps = 1920 if small else 640
    if small and args.velocity_loss is None:
        args.velocity_loss = 1.0
    if small and args.amplitude_loss is None:
        args.amplitude_loss = 1.0


def make_config(args, win, init_cfg):
    if init_cfg is not None:
        cfg = dict(init_cfg)
        if args.model and args.model != cfg["kind"]:
            raise ValueError(f"--init {args.init} is a {cfg['kind']} model, not {args.model}")
        # What the trained networks are built of cannot change.
        for key, given, net in (("disc_labels", args.disc_labels, "discriminator"),
                                ("reverse_encoder", args.reverse_encoder, "encoder"),
                                ("bidirectional_encoder", args.bidirectional_encoder, "encoder"),
                                ("decoder_clock", args.decoder_clock, "decoder")):
            if given is not None and (given == "on" if isinstance(given, str) else given) != cfg[key]:
                have = str(cfg[key]).lower() if isinstance(cfg[key], bool) else cfg[key]
                raise ValueError(f"--init {args.init} has {key} {have}; "
                                 f"--{key.replace('_', '-')} {given} cannot change a trained {net}")
        if args.batch:
            cfg["B"] = args.batch
        # A loss, not a network: it may change as training goes on.
        if args.velocity_loss is not None:
            cfg["velocity_loss"] = args.velocity_loss
        if args.amplitude_loss is not None:
            cfg["amplitude_loss"] = args.amplitude_loss
        return cfg
    kind = args.model or "saae"
    B, T, H, Z = st_model.PRESETS[args.config]
    extended = kind == "csaae" and args.config != "tiny"
    if args.config == "default":
        B = 32  # saae train's default batch with the default network (kTrainingDefaults)
    cfg = {"kind": kind, "B": args.batch or B, "T": T, "D": win.D, "H": args.hidden or H, "Z": args.latent or Z,
           "A": len(win.activities), "E": len(win.emotions), "disc_width": 256, "prior": "gaussian",
           # saae train's choice (saae_model.h's model_preset): with the
           # default and small networks, not with tiny (the peer's math), a
           # csaae's discriminator sees the labels, its encoder reads the
           # windows both ways and its decoder reads a clock.
           "disc_labels": kind == "csaae" and (args.disc_labels == "on" if args.disc_labels is not None
                                               else extended),
           # One encoder replaces the other, as in saae train.
           "reverse_encoder": (args.reverse_encoder == "on" if args.reverse_encoder is not None else False),
           "bidirectional_encoder": (args.bidirectional_encoder == "on" if args.bidirectional_encoder is not None
                                     else extended and args.reverse_encoder != "on"),
           "decoder_clock": (args.decoder_clock if args.decoder_clock is not None
                             else st_model.DEFAULT_DECODER_CLOCK if extended else 0),
           "velocity_loss": args.velocity_loss or 0.0,
           "amplitude_loss": args.amplitude_loss or 0.0}
    if args.disc_labels == "on" and kind != "csaae":
        raise ValueError("--disc-labels on needs a csaae (the discriminator sees the labels)")
    return cfg


def train(args):
    launched = "WORLD_SIZE" in os.environ
    world = int(os.environ.get("WORLD_SIZE", "1"))
    rank = int(os.environ.get("RANK", "0"))
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    cuda = torch.cuda.is_available() and args.device != "cpu"
    device = torch.device(f"cuda:{local_rank}" if cuda else "cpu")
    if cuda:
        torch.cuda.set_device(device)
    if launched:
        dist.init_process_group(backend="nccl" if cuda else "gloo")
    local_world = int(os.environ.get("LOCAL_WORLD_SIZE", "1"))
    torch.set_num_threads(args.threads or max(1, (os.cpu_count() or 1) // local_world))
    lead = rank == 0

    win = Windows(args.windows)
    init_meta = init_arrays = init_cfg = None
    if args.init:
        init_meta, init_arrays, init_cfg = read_model(args.init)
        for key in ("activities", "emotions"):
            if json.loads(init_meta[key]) != json.loads(win.meta[key]):
                raise ValueError(f"--init {args.init}: its {key} differ from those of {args.windows}")
        if init_cfg["D"] != win.D:
            raise ValueError(f"--init {args.init} has D = {init_cfg['D']}, the windows D = {win.D}")
        if init_cfg.get("prior", "gaussian") != "gaussian":
            raise ValueError(f"--init {args.init} has a {init_cfg['prior']} prior; this trainer has the gaussian one")
    size_to_data(args, win.count("train"))
    cfg = make_config(args, win, init_cfg)
    if cfg["T"] != win.T:
        raise ValueError(f"{args.windows} holds windows of {win.T} frames, the model wants {cfg['T']} "
                         f"(saae export-windows --window {cfg['T']})")
    N = win.count("train")
    if N == 0:
        raise ValueError(f"{args.windows}: no training windows")

    torch.manual_seed(args.seed)
    model = st_model.Saae(cfg)
    if init_arrays is not None:
        want = model.state_dict()
        for k, v in want.items():
            if k not in init_arrays or tuple(init_arrays[k].shape) != tuple(v.shape):
                raise ValueError(f"--init {args.init}: tensor {k} is missing or of the wrong shape")
        model.load_state_dict({k: torch.from_numpy(init_arrays[k].copy()) for k in want})
    model.to(device)
    net = model
    if launched:
        # The processes start from rank 0's weights (DDP broadcasts them);
        # each phase uses part of the model, hence find_unused_parameters.
        net = torch.nn.parallel.DistributedDataParallel(
            model, device_ids=[local_rank] if cuda else None, find_unused_parameters=True)

    B = cfg["B"]
    steps_per_epoch = max(1, N // (B * world))
    total = args.steps if args.steps >= 0 else max(args.epochs * steps_per_epoch, args.min_steps)
    epochs = math.ceil(total / steps_per_epoch)
    # saae train's budget_lr: a run longer than --lr-full-steps peaks lower.
    peak = args.lr * math.sqrt(args.lr_full_steps / total) if 0 < args.lr_full_steps < total else args.lr
    # saae train's adversarial_ramp_length: a run that its --epochs set (not
    # --steps, not lengthened to --min-steps) ends the ramp by its
    # --adversarial-ramp-epochs-th epoch at the latest.
    # An --adversarial-ramp given is the ramp whatever the run's length.
    ramp = 2000 if args.adversarial_ramp is None else args.adversarial_ramp
    if (args.adversarial_ramp is None and ramp > 0 and args.adversarial_ramp_epochs > 0 and args.steps < 0
            and args.epochs * steps_per_epoch >= total):
        ramp = min(ramp, args.adversarial_ramp_epochs * steps_per_epoch)
    opts = st_model.make_optimizers(model, peak)
    prev = json.loads(init_meta["training"]) if init_meta else {}
    if lead:
        say(f"{args.windows}: {N} training windows of {win.T} frames, {win.count('val')} validation, D = {win.D}, "
            f"{len(win.activities)} activities, {len(win.emotions)} emotions; model {cfg['kind']} "
            f"(B {B} x {world} process{'es' if world > 1 else ''}, H {cfg['H']}, Z {cfg['Z']}"
            f"{', disc_labels' if cfg['disc_labels'] else ''}) on {device.type}"
            + (f" ({'nccl' if cuda else 'gloo'})" if launched else "")
            + (f"; continuing {args.init} after {prev.get('steps', 0)} steps" if args.init else ""))

    batch_gen = np.random.default_rng(args.seed)  # the same permutation in every process
    prior_gen = torch.Generator().manual_seed(args.seed * 1000003 + rank)
    tty = sys.stderr.isatty()
    step, history, epoch_rows = 0, [], []
    lr = float(prev.get("lr", args.lr)) if total == 0 else peak
    t0 = rate_t = time.time()
    rate_step, rate, last_print = 0, 0.0, 0.0
    last = (0.0, 0.0, 0.0, 0.0)
    for e in range(epochs):
        order = batch_gen.permutation(N)
        sums = np.zeros(4)
        counted = 0
        for s in range(steps_per_epoch):
            if step >= total:
                break
            pos = (s * B * world + rank * B + np.arange(B)) % N
            x, c, act, emo = win.batch("train", order[pos], cfg, device)
            z_real = torch.randn(B, cfg["Z"], generator=prior_gen).to(device)
            lr = st_model.scheduled_lr(args.schedule, peak, step, total, args.warmup, args.floor)
            st_model.set_lr(opts, lr, st_model.adversarial_ratio_at(
                0.1, args.adversarial_lr_ratio, ramp, int(prev.get("steps", 0)) + step))
            out = st_model.train_step(net, model, opts, x, c, z_real)
            losses = torch.stack([out[k].to(device).float() for k in ("L_rec", "L_D", "L_G", "acc")])
            if world > 1:
                dist.all_reduce(losses, op=dist.ReduceOp.SUM)
                losses /= world
            last = tuple(float(v) for v in losses.cpu())
            if not all(math.isfinite(v) for v in last[:3]):
                raise RuntimeError(f"non-finite loss at step {step + 1} (L_rec {last[0]}, L_D {last[1]}, "
                                   f"L_G {last[2]}); try a lower --lr")
            step += 1
            history.append((e + 1, step, *last))
            sums += last
            counted += 1
            now = time.time()
            if now - rate_t >= 0.5 or rate == 0:
                rate = (step - rate_step) / max(now - rate_t, 1e-9)
                rate_t, rate_step = now, step
            if args.save_every > 0 and step % args.save_every == 0 and step < total and lead:
                # A checkpoint as saae train's periodic saves are: the weights
                # and the run so far, without the latents fitted at the end
                # (saae label-latents adds a csaae's to it).
                write_model(args.out, model, cfg, win, {}, {
                    "epochs": int(prev.get("epochs", 0)) + e, "steps": int(prev.get("steps", 0)) + step,
                    "L_rec": last[0], "L_D": last[1], "L_G": last[2], "disc_acc": last[3], "val_L_rec": 0.0,
                    "lr": lr, "seconds": float(prev.get("seconds", 0.0)) + now - t0})
            if lead and tty and now - last_print > 0.2:
                print("\r" + progress_line(e + 1, epochs, step, total, last, rate) + "\033[K", end="",
                      file=sys.stderr, flush=True)
                last_print = now
        v = val_loss(model, win, cfg, rank, world, device, B)
        mean = sums / max(1, counted)
        epoch_rows.append((e + 1, step, *mean, v))
        if lead and not tty:
            print(progress_line(e + 1, epochs, step, total, last, rate), file=sys.stderr, flush=True)
    if lead and tty:
        print(file=sys.stderr)

    if world > 1:
        # DistributedDataParallel keeps the replicas equal by averaging every
        # phase's gradients; a phase it did not see would let them drift.
        total_w = torch.stack([p.detach().double().sum() for p in model.parameters()]).sum().reshape(1)
        lo, hi = total_w.clone(), total_w.clone()
        dist.all_reduce(lo, op=dist.ReduceOp.MIN)
        dist.all_reduce(hi, op=dist.ReduceOp.MAX)
        if float(lo) != float(hi):
            raise RuntimeError(f"the processes' weights drifted apart ({float(lo)!r} against {float(hi)!r})")
        if lead:
            say(f"the {world} processes' weights are identical after {step} steps")
    stats = code_stats(model, win, cfg, rank, world, device, max(B, 256))
    if lead:
        latents = fit_codes(stats, cfg)
        val = epoch_rows[-1][-1] if epoch_rows else float(prev.get("val_L_rec", -1.0))
        if not epoch_rows:  # no step: the losses of the run that made --init
            last = tuple(float(prev.get(k, 0.0)) for k in ("L_rec", "L_D", "L_G", "disc_acc"))
        training = {"epochs": int(prev.get("epochs", 0)) + epochs, "steps": int(prev.get("steps", 0)) + step,
                    "L_rec": last[0], "L_D": last[1], "L_G": last[2], "disc_acc": last[3],
                    "val_L_rec": max(val, 0.0), "lr": lr,
                    "seconds": float(prev.get("seconds", 0.0)) + time.time() - t0}
        write_model(args.out, model, cfg, win, latents, training)
        csv = args.out[:-len(".safetensors")] + ".csv" if args.out.endswith(".safetensors") else args.out + ".csv"
        st_io.write_atomic(csv, loss_history_csv(history, epoch_rows).encode())
        say(f"wrote {args.out} and {csv} ({step} steps, L_rec {last[0]:.4f}, val L_rec {val:.4f})")
    if launched:
        # The DDP wrapper goes first, while the process group still holds its
        # own reference: left to the end, the wrapper's Reducer drops the
        # group's last reference and ~ProcessGroupGloo joins a gloo worker
        # that waits for the GIL this thread holds (a hang of torch 1.13 seen
        # once in the torch:ddp test, rank 0 stuck after writing its model).
        del net
        dist.barrier()
        dist.destroy_process_group()
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="Start several processes with python3 -m torch.distributed.run "
                                       "(README, 'Training at scale').")
    p.add_argument("--windows", help="windows file (saae export-windows)")
    p.add_argument("--model", choices=["seq2seq", "saae", "csaae"], help="model kind (default saae, or --init's)")
    p.add_argument("--out", "-o", help="model file to write (MODEL.safetensors; MODEL.csv beside it)")
    p.add_argument("--init", help="continue from this model file (saae train's or this script's)")
    p.add_argument("--config", default="default", choices=sorted(st_model.PRESETS),
                   help="network sizes: default (B 32, T 64, H 256, Z 32; H 128 on a small corpus, at most 384 "
                        "training windows, as saae train), small (H 128) or tiny (B 8, T 16, H 32, Z 8)")
    p.add_argument("--batch", type=int, default=0, help="windows per step and process (default: the configuration's)")
    p.add_argument("--hidden", type=int, default=0, help="GRU width H instead of the configuration's")
    p.add_argument("--latent", type=int, default=0, help="latent size Z instead of the configuration's")
    p.add_argument("--disc-labels", choices=["on", "off"],
                   help="csaae: the discriminator sees [z ; c] (the model file's config disc_labels; "
                        "default on, off with --config tiny, as saae train)")
    p.add_argument("--reverse-encoder", choices=["on", "off"],
                   help="the encoder reads each window last frame first (config reverse_encoder; default off; "
                        "on, it replaces the default's --bidirectional-encoder, as in saae train)")
    p.add_argument("--bidirectional-encoder", choices=["on", "off"],
                   help="the encoder reads each window both ways (config bidirectional_encoder; default on "
                        "for a csaae, off with --config tiny, --reverse-encoder on or another model, as saae train)")
    p.add_argument("--decoder-clock", type=int, choices=range(0, 17), metavar="N",
                   help="octaves of the decoder's clock, periods 4, 8, ... frames (config decoder_clock; default 5 "
                        "for a csaae, 0 with --config tiny or another model, as saae train)")
    p.add_argument("--velocity-loss", type=loss_weight, default=None, metavar="W",
                   help="weight of a velocity term in the reconstruction loss, the squared error of the "
                        "frame-to-frame steps, 0 to 100 as in saae train (config velocity_loss; default 0, 1 "
                        "with --config default on a small corpus, or the --init file's)")
    p.add_argument("--amplitude-loss", type=loss_weight, default=None, metavar="W",
                   help="weight of an amplitude term in the reconstruction loss, each feature's spread and speed "
                        "over the window against the real window's, 0 to 100 as in saae train (config "
                        "amplitude_loss; default 0, 1 with --config default on a small corpus, or the --init "
                        "file's)")
    p.add_argument("--adversarial-lr-ratio", type=float, default=0.5,
                   help="the discriminator's and regulariser's lr over the autoencoder's, reached after "
                        "--adversarial-ramp steps from 0.1 (saae train's defaults)")
    p.add_argument("--adversarial-ramp", type=int, default=None,
                   help="steps over which the adversarial ratio grows from 0.1 (default 2000; 0: the ratio "
                        "throughout); given, it is the ramp whatever the run's length")
    p.add_argument("--adversarial-ramp-epochs", type=int, default=18,
                   help="a run that its --epochs set ends the ramp by this epoch at the latest; one lengthened to "
                        "--min-steps keeps --adversarial-ramp (0: --adversarial-ramp alone), as saae train")
    p.add_argument("--steps", type=int, default=-1,
                   help="optimisation steps (0: none, only the latents are fitted again; default: --epochs, "
                        "at least --min-steps)")
    p.add_argument("--epochs", type=int, default=50, help="passes over the training windows without --steps")
    p.add_argument("--min-steps", type=int, default=None,
                   help="at least this many steps without --steps (default 640; 1920 on a small corpus with "
                        "--config default, as saae train)")
    p.add_argument("--lr", type=float, default=5e-3, help="autoencoder learning rate, the schedule's peak for a run "
                   "of at most --lr-full-steps steps (the adversarial ones follow it, see --adversarial-lr-ratio)")
    p.add_argument("--lr-full-steps", type=int, default=None,
                   help="a longer run peaks at --lr x sqrt(this / its steps), as saae train (0: --lr throughout; "
                        "default as --min-steps)")
    p.add_argument("--schedule", default="cosine", choices=["cosine", "constant"], help="as saae train's --schedule")
    p.add_argument("--warmup", type=float, default=0.05, help="cosine: fraction of the steps warming up")
    p.add_argument("--floor", type=float, default=0.05, help="cosine: the last step's lr as a fraction of --lr")
    p.add_argument("--save-every", type=int, default=0,
                   help="also write --out every N steps (weights only; 0: only at the end)")
    p.add_argument("--seed", type=int, default=1, help="seed of the initial weights, batch order and prior samples")
    p.add_argument("--threads", type=int, default=0, help="torch threads per process (0: the cores shared out)")
    p.add_argument("--device", default="auto", choices=["auto", "cpu"], help="auto: a GPU per process where there are GPUs")
    p.add_argument("--replay", help="run the steps of a replay file (tests/torch/write_replay.cpp) and compare "
                                    "the losses with the Eigen trainer's")
    p.add_argument("--tol", type=float, default=1e-4, help="--replay: largest relative loss difference allowed")
    args = p.parse_args(argv)
    try:
        if args.replay:
            return replay(args)
        if not args.windows or not args.out:
            p.error("--windows and --out are needed (or --replay)")
        return train(args)
    except (ValueError, OSError, RuntimeError) as e:
        say(f"error: {e}")
        return 1


if __name__ == "__main__":
    sys.exit(main())
