// core/nn/adam.h: Adam over flat parameter buffers, with global-norm clipping.
//
// The moments m and v are flat buffers parallel to the parameters of one
// optimiser group (possibly several networks laid end to end, e.g. encoder
// then decoder), never keyed by address. The update follows PyTorch 1.13:
//   m = b1 m + (1-b1) g;  v = b2 v + (1-b2) g^2
//   p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) + eps)
// Clipping follows torch.nn.utils.clip_grad_norm_: g *= min(1, 5/(norm+1e-6)).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace saae {

struct AdamState {
  std::vector<float> m, v;  // parallel to the group's parameters
  long t = 0;               // steps taken
  float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f;
};

AdamState make_adam(std::size_t n, float lr, float beta1, float beta2);

// Global L2 norm over several gradient buffers (accumulated in double).
float global_norm(std::span<const std::span<const float>> grads);

// Scales the gradients by min(1, max_norm/(norm+1e-6)) and returns the norm
// before clipping.
float clip_global_norm(std::span<const std::span<float>> grads, float max_norm);

// One Adam step on the group (params[i] paired with grads[i]; the moments run
// over their concatenation). Sizes must add up to state.m.size().
void adam_step(AdamState& state, std::span<const std::span<float>> params,
               std::span<const std::span<const float>> grads);

}  // namespace saae
