// app/studio/overloaded.h: a visitor made of lambdas, one per alternative,
// for std::visit over the studio's commands.
#pragma once

namespace saae::app {

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

}  // namespace saae::app
