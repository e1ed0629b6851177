// core/data/dataset_id.h: a short id of what a dataset holds, so that a model
// file and an evaluator cache can tell whether a folder is the data they
// were made from.
#pragma once

#include <string>

#include "core/data/dataset.h"

namespace saae {

// Hash (FNV-1a 64, hex) of the clip names, frame counts and label names of
// every clip, in order: what an evaluator was trained on. Two datasets with
// the same fingerprint give the same training and test windows.
std::string dataset_fingerprint(const Dataset& dataset);

}  // namespace saae
