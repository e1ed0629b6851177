// core/data/split.h: the two ways to split a dataset into training,
// validation and test clips, by clip or by take.
//
// By clip (split_by_clip, core/data/dataset.h), each clip goes to one side on
// its own: the test clips are other performances of label pairs whose other
// takes the model trained on. By take, every clip of a take number goes to
// the same side, so that the test holds whole take numbers the model never
// saw: Bandai Namco's dataset-2 recorded takes 001-010 of every (content,
// style) pair, and the takes a user brings next are later ones. A clip's
// take number is the number its name ends in (dataset-2_walk_active_007,
// the demo corpus's walk_happy_3, a labels.csv row's take12.bvh).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/data/dataset.h"

namespace saae {

enum class SplitBy { clip, take };

// "clip" or "take", and back; parse_split_by throws saae::Error on anything else.
std::string_view split_by_name(SplitBy by);
SplitBy parse_split_by(std::string_view name);

// The take number a clip name ends in: its trailing digits ("..._007" is 7),
// nullopt when it ends in none or in more than nine.
std::optional<int> take_number(std::string_view clip_name);

// Deterministic split of whole take numbers from a seed: the take numbers
// are shuffled and dealt out in turn to the split furthest below its share
// of the clips, and every split with a non-zero fraction gets at least one
// take number. Throws saae::Error naming the dataset (and the clip) when a
// clip's name has no take number, when there are fewer take numbers than
// splits to fill, or on negative or all-zero fractions.
Split split_by_take(const Dataset& dataset, std::uint64_t seed,
                    const SplitFractions& fractions = {});

// split_by_clip or split_by_take.
Split make_split(const Dataset& dataset, SplitBy by, std::uint64_t seed,
                 const SplitFractions& fractions = {});

// The take numbers of the listed clips, ascending, each once (clips without
// one are skipped).
std::vector<int> takes_of(const Dataset& dataset, std::span<const int> clips);

}  // namespace saae
