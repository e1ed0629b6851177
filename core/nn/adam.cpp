// core/nn/adam.cpp: Adam and global-norm clipping over flat buffers (see adam.h).
#include "core/nn/adam.h"

#include <cassert>
#include <cmath>

namespace saae {

AdamState make_adam(std::size_t n, float lr, float beta1, float beta2) {
  AdamState s;
  s.m.assign(n, 0.0f);
  s.v.assign(n, 0.0f);
  s.lr = lr;
  s.beta1 = beta1;
  s.beta2 = beta2;
  return s;
}

float global_norm(std::span<const std::span<const float>> grads) {
  double sum = 0;
  for (auto g : grads)
    for (float x : g) sum += static_cast<double>(x) * x;
  return static_cast<float>(std::sqrt(sum));
}

float clip_global_norm(std::span<const std::span<float>> grads, float max_norm) {
  double sum = 0;
  for (auto g : grads)
    for (float x : g) sum += static_cast<double>(x) * x;
  const float norm = static_cast<float>(std::sqrt(sum));
  const float coef = max_norm / (norm + 1e-6f);
  if (coef < 1.0f)
    for (auto g : grads)
      for (float& x : g) x *= coef;
  return norm;
}

void adam_step(AdamState& s, std::span<const std::span<float>> params,
               std::span<const std::span<const float>> grads) {
  assert(params.size() == grads.size());
  ++s.t;
  // The bias corrections in double, as PyTorch computes them in Python floats.
  const double bc1 = 1.0 - std::pow(static_cast<double>(s.beta1), static_cast<double>(s.t));
  const double bc2 = 1.0 - std::pow(static_cast<double>(s.beta2), static_cast<double>(s.t));
  const float step = static_cast<float>(s.lr / bc1);
  const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
  const float b1 = s.beta1, b2 = s.beta2, eps = s.eps;
  std::size_t k = 0;
  for (std::size_t i = 0; i < params.size(); ++i) {
    float* p = params[i].data();
    const float* g = grads[i].data();
    float* m = s.m.data() + k;
    float* v = s.v.data() + k;
    const std::size_t n = params[i].size();
    assert(grads[i].size() == n && k + n <= s.m.size());
    for (std::size_t j = 0; j < n; ++j) {
      m[j] = b1 * m[j] + (1.0f - b1) * g[j];
      v[j] = b2 * v[j] + (1.0f - b2) * g[j] * g[j];
      p[j] -= step * (m[j] / (std::sqrt(v[j]) / bc2_sqrt + eps));
    }
    k += n;
  }
}

}  // namespace saae
