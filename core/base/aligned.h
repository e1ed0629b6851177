// core/base/aligned.h: vectors whose data start on Eigen's widest packet boundary.
//
// Eigen's vectorised reductions (sums, dot products, matrix-vector products)
// peel a different number of leading scalars depending on where the data
// start, which changes the rounding. Keeping every buffer that feeds them
// aligned the same way makes a training run bit-identical from one run (and
// one allocation) to the next, as long as the thread count is the same.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace saae {

template <class T>
using AlignedVector = std::vector<T, Eigen::aligned_allocator<T>>;

}  // namespace saae
