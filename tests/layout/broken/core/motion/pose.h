// A header that breaks the layering on purpose: core/motion may not include
// core/eval, which comes after it. The test layout:rejects-upward-include
// runs the layout check on this folder and expects it to fail.
#pragma once
#include "core/eval/score.h"
