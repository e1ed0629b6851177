"""The studio's models in PyTorch: the SAAE of ../shared/design/saae-model.md
(seq2seq, saae, csaae), with the studio's discriminator option disc_labels.

Everything here follows the Eigen code it must agree with step for step
(core/model/saae_net.h, saae_model.cpp, trainer.cpp):
  - parameter names and shapes are the model file's (enc.weight_ih_l0,
    dec_y.bias, disc.4.weight, ...), so a state_dict is a model file's tensors;
  - one step is three phases with three Adams: reconstruction (encoder and
    decoder, lr), discriminator (lr times the adversarial ratio, betas
    0.5/0.999) on z_real ~ p(z) and z_fake = Enc(x) after phase 1's update,
    regulariser (encoder only, the same lr) through the updated discriminator; gradients clipped to global norm 5 per
    group before each Adam step;
  - the learning rate follows saae train's schedule (scheduled_lr), and the
    adversarial ratio its warm-up (adversarial_ratio_at; the spec's 0.1
    throughout with no warm-up).
With disc_labels (csaae only) the discriminator sees [z ; c]: z_real is
paired with the batch's own c, and so is Enc(x, c). With reverse_encoder the
encoder reads each window last frame first; with bidirectional_encoder it
reads it both ways, z = W_z [h_T ; h_T^reverse] + b_z; with decoder_clock = n the
decoder's input at step t is [k_t ; z ; c], k_t the sin and cos of
2 pi t / p for p = 4, 8, ..., 4 * 2^(n-1) frames (saae_model.h).
"""

import math

import torch
import torch.nn.functional as F
from torch import nn

CLIP = 5.0
ADV_LR_RATIO = 0.1  # the spec's ratio (1e-4 against 1e-3); saae train now ramps it up (train.py)

PRESETS = {  # B, T, H, Z as core/model/saae_model.cpp's model_preset
    "default": (64, 64, 256, 32),
    "small": (64, 64, 128, 32),
    "tiny": (8, 16, 32, 8),
}
DEFAULT_DECODER_CLOCK = 5  # saae_model.h's default_decoder_clock: the default and small csaae's octaves


def condition_width(cfg):
    return cfg["A"] + cfg["E"] if cfg["kind"] == "csaae" else 0


def clock_inputs(cfg):
    return 2 * int(cfg.get("decoder_clock", 0))


def decoder_clock(cfg, T, dtype=torch.float32, device=None):
    """The decoder's clock (T, P): core/model/saae_net.h's decoder_clock_inputs."""
    t = torch.arange(T, dtype=torch.float64, device=device)
    cols = []
    for k in range(int(cfg.get("decoder_clock", 0))):
        a = 2.0 * math.pi * t / (4.0 * 2 ** k)
        cols += [torch.sin(a), torch.cos(a)]
    return (torch.stack(cols, 1) if cols else torch.zeros(T, 0, dtype=torch.float64, device=device)).to(dtype)


def disc_input_width(cfg):
    return cfg["Z"] + (condition_width(cfg) if cfg.get("disc_labels") else 0)


class Saae(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        D, H, Z, C, W = cfg["D"], cfg["H"], cfg["Z"], condition_width(cfg), cfg["disc_width"]
        self.cfg = dict(cfg)
        bi = bool(cfg.get("bidirectional_encoder"))
        # Time-major; rows of weight_* are the gates r, u, n; bidirectional, the
        # *_reverse weights read the window last frame first.
        self.enc = nn.GRU(D + C, H, bidirectional=bi)
        self.enc_z = nn.Linear(2 * H if bi else H, Z)
        self.dec_h0 = nn.Linear(Z + C, H)
        self.dec = nn.GRU(clock_inputs(cfg) + Z + C, H)  # input [clock ; z ; c] at every step, no output feedback
        self.dec_y = nn.Linear(H, D)
        self.disc = nn.Sequential(nn.Linear(disc_input_width(cfg), W), nn.LeakyReLU(0.2), nn.Linear(W, W),
                                  nn.LeakyReLU(0.2), nn.Linear(W, 1))

    def encode(self, x, c):
        """x (B,T,D), c (B,C) -> z (B,Z); h_0 = 0."""
        if self.cfg.get("reverse_encoder"):
            x = x.flip(1)
        inp = torch.cat([x, c.unsqueeze(1).expand(-1, x.shape[1], -1)], 2) if c.shape[1] else x
        _, h = self.enc(inp.transpose(0, 1))
        return self.enc_z(torch.cat([h[0], h[1]], 1) if self.cfg.get("bidirectional_encoder") else h[0])

    def decode(self, z, c, T):
        """z (B,Z), c (B,C) -> y (B,T,D)."""
        zc = torch.cat([z, c], 1)
        h0 = torch.tanh(self.dec_h0(zc))
        inp = zc.unsqueeze(0).expand(T, -1, -1)
        if clock_inputs(self.cfg):
            k = decoder_clock(self.cfg, T, zc.dtype, zc.device)
            inp = torch.cat([k.unsqueeze(1).expand(-1, zc.shape[0], -1), inp], 2)
        out, _ = self.dec(inp.contiguous(), h0.unsqueeze(0))
        return self.dec_y(out).transpose(0, 1)

    def critic(self, z, c):
        return self.disc(torch.cat([z, c], 1) if self.cfg.get("disc_labels") else z).squeeze(1)

    def forward(self, phase, x, c, z_real=None):
        """One phase's loss, so that DistributedDataParallel sees a forward
        before each backward: 'ae' (L_rec, the loss trained: L_rec plus the
        config's velocity_loss times the squared error of the frame-to-frame
        steps, plus its amplitude_loss times the squared differences of each
        feature's spread and speed over the window, as core/model/saae_net.h's
        rec_loss); 'd' (L_D, accuracy), the encoder run without gradient; 'g' L_G."""
        if phase == "ae":
            y = self.decode(self.encode(x, c), c, x.shape[1])
            L_rec = F.mse_loss(y, x)
            trained = L_rec
            w = float(self.cfg.get("velocity_loss", 0.0))
            if w > 0 and x.shape[1] > 1:
                trained = trained + w * F.mse_loss(y[:, 1:] - y[:, :-1], x[:, 1:] - x[:, :-1])
            a = float(self.cfg.get("amplitude_loss", 0.0))
            if a > 0 and x.shape[1] > 1:
                def spread(v):
                    return torch.sqrt(v.var(1, unbiased=False) + 1e-4)

                def speed(v):
                    return torch.sqrt(((v[:, 1:] - v[:, :-1]) ** 2).mean(1) + 1e-4)
                trained = trained + a * ((spread(y) - spread(x)) ** 2 + (speed(y) - speed(x)) ** 2).mean()
            return L_rec, trained
        if phase == "d":
            with torch.no_grad():
                z_fake = self.encode(x, c)
            real, fake = self.critic(z_real, c), self.critic(z_fake, c)
            loss = F.binary_cross_entropy_with_logits(real, torch.ones_like(real)) + \
                F.binary_cross_entropy_with_logits(fake, torch.zeros_like(fake))
            acc = ((real > 0).float().sum() + (fake < 0).float().sum()) / (2 * real.shape[0])
            return loss, acc.detach()
        if phase == "g":
            logit = self.critic(self.encode(x, c), c)
            return F.binary_cross_entropy_with_logits(logit, torch.ones_like(logit))
        raise ValueError(phase)


def groups(model):
    """The parameters of the three optimisers: autoencoder, discriminator, encoder."""
    enc = [*model.enc.parameters(), *model.enc_z.parameters()]
    dec = [*model.dec_h0.parameters(), *model.dec.parameters(), *model.dec_y.parameters()]
    return enc + dec, list(model.disc.parameters()), enc


def make_optimizers(model, lr):
    ae, d, g = groups(model)
    return (torch.optim.Adam(ae, lr=lr, betas=(0.9, 0.999), eps=1e-8),
            torch.optim.Adam(d, lr=lr * ADV_LR_RATIO, betas=(0.5, 0.999), eps=1e-8),
            torch.optim.Adam(g, lr=lr * ADV_LR_RATIO, betas=(0.5, 0.999), eps=1e-8))


def set_lr(opts, lr, ratio=ADV_LR_RATIO):
    """The autoencoder's lr, and `ratio` times it for the adversarial groups."""
    for opt, f in zip(opts, (1.0, ratio, ratio)):
        for grp in opt.param_groups:
            grp["lr"] = lr * f


def adversarial_ratio_at(start, ratio, ramp_steps, step):
    """core/model/trainer.cpp's adversarial_ratio_at: from start to ratio
    linearly over the first ramp_steps steps, then ratio."""
    if ramp_steps <= 0 or step >= ramp_steps:
        return ratio
    return start + (ratio - start) * max(0, step) / ramp_steps


def scheduled_lr(schedule, lr, step, total, warmup=0.05, floor=0.05):
    """core/model/trainer.cpp's scheduled_lr, in doubles, rounded to float32
    as the C++ returns it."""
    if schedule == "constant" or total <= 1:
        return lr
    t = min(max(step / (total - 1), 0.0), 1.0)
    w = min(max(warmup, 0.0), 0.5)
    if t < w:
        v = lr * (0.1 + 0.9 * t / w)
    else:
        u = (t - w) / (1.0 - w) if w < 1.0 else 1.0
        f = min(max(floor, 0.0), 1.0)
        v = lr * (f + (1.0 - f) * 0.5 * (1.0 + math.cos(math.pi * u)))
    return float(torch.tensor(v, dtype=torch.float32))


def train_step(net, model, opts, x, c, z_real):
    """One three-phase step. `net` is what is called (the model, or its
    DistributedDataParallel wrapper, which averages the gradients over the
    processes); `model` the module itself. Returns the losses, the
    discriminator's accuracy and the pre-clip gradient norms."""
    ae, d, g = groups(model)
    opt_ae, opt_d, opt_g = opts
    model.zero_grad(set_to_none=True)
    L_rec, objective = net("ae", x, c)
    objective.backward()
    n_ae = nn.utils.clip_grad_norm_(ae, CLIP)
    opt_ae.step()
    out = {"L_rec": L_rec.detach(), "L_D": torch.zeros(()), "L_G": torch.zeros(()), "acc": torch.zeros(()),
           "norm_ae": n_ae, "norm_d": torch.zeros(()), "norm_g": torch.zeros(())}
    if model.cfg["kind"] == "seq2seq":
        return out
    model.zero_grad(set_to_none=True)
    L_D, acc = net("d", x, c, z_real)
    L_D.backward()
    out["norm_d"] = nn.utils.clip_grad_norm_(d, CLIP)
    opt_d.step()
    model.zero_grad(set_to_none=True)
    L_G = net("g", x, c)
    L_G.backward()
    out["norm_g"] = nn.utils.clip_grad_norm_(g, CLIP)
    opt_g.step()
    out.update(L_D=L_D.detach(), L_G=L_G.detach(), acc=acc)
    return out
