// core/model/step_series.h: an append-only series whose copies share their past.
//
// The trainer publishes its loss history in every snapshot. Copying a plain
// vector would make each publish cost as much as the whole run so far; here
// records go into chunks of kChunk, and a chunk once full is frozen behind a
// shared_ptr<const>, so a copy shares every full chunk and duplicates only
// the partial last one (fewer than kChunk records) and one pointer per chunk.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

namespace saae {

template <class Record>
class StepSeries {
 public:
  static constexpr std::size_t kChunk = 1024;

  void push_back(const Record& r) {
    tail_.push_back(r);
    if (tail_.size() == kChunk) {
      full_.push_back(std::make_shared<const std::vector<Record>>(std::move(tail_)));
      tail_ = {};
      tail_.reserve(kChunk);
    }
  }
  std::size_t size() const { return full_.size() * kChunk + tail_.size(); }
  bool empty() const { return size() == 0; }
  const Record& operator[](std::size_t i) const {
    return i / kChunk < full_.size() ? (*full_[i / kChunk])[i % kChunk] : tail_[i - full_.size() * kChunk];
  }
  const Record& back() const { return (*this)[size() - 1]; }
  // Every record in order, e.g. for a plot or a CSV.
  std::vector<Record> to_vector() const {
    std::vector<Record> out;
    out.reserve(size());
    for (const auto& c : full_) out.insert(out.end(), c->begin(), c->end());
    out.insert(out.end(), tail_.begin(), tail_.end());
    return out;
  }
  // What a copy duplicates: the records of the partial chunk (the full
  // chunks are shared).
  std::size_t unshared_records() const { return tail_.size(); }
  // The frozen chunks, for checking that copies share them.
  const std::vector<std::shared_ptr<const std::vector<Record>>>& full_chunks() const { return full_; }

 private:
  std::vector<std::shared_ptr<const std::vector<Record>>> full_;
  std::vector<Record> tail_;
};

}  // namespace saae
