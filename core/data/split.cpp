// core/data/split.cpp: the take split of core/data/split.h (the clip split is in
// core/data/dataset.cpp, beside the windows it feeds).
#include "core/data/split.h"

#include <algorithm>
#include <array>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/base/random.h"

namespace saae {

std::string_view split_by_name(SplitBy by) {
  return by == SplitBy::take ? "take" : "clip";
}

SplitBy parse_split_by(std::string_view name) {
  if (name == "clip") return SplitBy::clip;
  if (name == "take") return SplitBy::take;
  throw Error("a split is by 'clip' or by 'take', not '" + std::string(name) + "'");
}

std::optional<int> take_number(std::string_view name) {
  std::size_t first = name.size();
  while (first > 0 && name[first - 1] >= '0' && name[first - 1] <= '9') --first;
  const std::size_t digits = name.size() - first;
  if (digits == 0 || digits > 9) return std::nullopt;
  int n = 0;
  for (std::size_t i = first; i < name.size(); ++i) n = n * 10 + (name[i] - '0');
  return n;
}

Split split_by_take(const Dataset& dataset, std::uint64_t seed, const SplitFractions& fr) {
  const std::array<double, 3> share{fr.train, fr.val, fr.test};
  double total = 0;
  for (double s : share) {
    if (!(s >= 0.0)) throw Error("split fractions must not be negative");
    total += s;
  }
  if (!(total > 0.0)) throw Error("split fractions must not all be zero");
  // Clips grouped by take number, the groups in ascending take order so that
  // the shuffle below alone decides where each goes.
  std::map<int, std::vector<int>> by_take;
  for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i) {
    const Clip& c = dataset.clips[i];
    const std::optional<int> take = take_number(c.name);
    if (!take)
      throw Error(
          dataset.source +
          ": a split by take needs a take number at the end of every clip's name (NAME_TAKE, "
          "as in Bandai's dataset-K_CONTENT_STYLE_TAKE.bvh); '" +
          (c.path.empty() ? c.name : c.path) + "' has none (split it by clip instead)");
    by_take[*take].push_back(i);
  }
  std::vector<int> order;
  for (const auto& [take, clips] : by_take) order.push_back(take);
  std::mt19937_64 g(seed);
  shuffle_portable(order, g);
  // Dealt by clips rather than by take numbers, so that a take number with
  // few clips does not take a whole share.
  std::array<std::vector<int>, 3> takes;
  std::array<double, 3> count{0, 0, 0};
  double dealt = 0;
  for (int take : order) {
    const double n = static_cast<double>(by_take[take].size());
    dealt += n;
    int best = 0;
    double best_deficit = -1e300;
    for (int s = 0; s < 3; ++s) {
      if (share[s] <= 0) continue;
      const double deficit = dealt * share[s] / total - count[s];
      if (deficit > best_deficit + 1e-12) {
        best_deficit = deficit;
        best = s;
      }
    }
    takes[best].push_back(take);
    count[best] += n;
  }
  // Every split that asked for clips gets a take number, taken from the
  // split with the most take numbers while it keeps one.
  for (int s = 0; s < 3; ++s) {
    if (share[s] <= 0 || !takes[s].empty()) continue;
    int largest = 0;
    for (int k = 1; k < 3; ++k)
      if (takes[k].size() > takes[largest].size()) largest = k;
    if (takes[largest].size() < 2) {
      int wanted = 0;
      for (double f : share) wanted += f > 0;
      std::string found;
      for (const auto& [take, clips] : by_take)
        found += (found.empty() ? "" : ", ") + std::to_string(take) + " (" +
                 std::to_string(clips.size()) + (clips.size() == 1 ? " clip)" : " clips)");
      throw Error(dataset.source + ": a split by take needs at least " + std::to_string(wanted) +
                  " take numbers, one for each of training, validation and test; its clips have " +
                  std::to_string(by_take.size()) + ": " + found + " (split it by clip instead)");
    }
    // Its take number of the fewest clips, so that the split it leaves
    // keeps most of its share.
    std::vector<int>& from = takes[largest];
    auto smallest = from.end() - 1;
    for (auto it = from.begin(); it != from.end(); ++it)
      if (by_take[*it].size() < by_take[*smallest].size()) smallest = it;
    takes[s].push_back(*smallest);
    from.erase(smallest);
  }
  std::array<std::vector<int>, 3> out;
  for (int s = 0; s < 3; ++s) {
    for (int take : takes[s])
      out[s].insert(out[s].end(), by_take[take].begin(), by_take[take].end());
    std::sort(out[s].begin(), out[s].end());
  }
  return {std::move(out[0]), std::move(out[1]), std::move(out[2])};
}

Split make_split(const Dataset& dataset, SplitBy by, std::uint64_t seed,
                 const SplitFractions& fractions) {
  return by == SplitBy::take ? split_by_take(dataset, seed, fractions)
                             : split_by_clip(dataset, seed, fractions);
}

std::vector<int> takes_of(const Dataset& dataset, std::span<const int> clips) {
  std::vector<int> out;
  for (int c : clips)
    if (const std::optional<int> t = take_number(dataset.clips.at(c).name)) out.push_back(*t);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace saae
