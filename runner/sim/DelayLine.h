// A delay of whole physics steps: push() stores this step's value and returns the one pushed
// `steps` pushes ago. Used for the realistic plant's command and sensor latencies in both engines;
// its storage is sized once, so a push copies into place and allocates nothing for fixed-size values.
#pragma once

#include <cmath>
#include <vector>

namespace stairlab {

template <class T>
class DelayLine {
 public:
  // Room for latency_s / dt_s whole steps, every slot holding `value`.
  void start(double latency_s, double dt_s, const T& value) {
    ring_.assign(static_cast<size_t>(std::lround(latency_s / dt_s)) + 1, value);
    head_ = 0;
  }
  // Every slot holds `value` (a new run: the past is the present).
  void fill(const T& value) {
    for (T& slot : ring_) slot = value;
    head_ = 0;
  }
  const T& push(const T& value) {
    const int n = static_cast<int>(ring_.size());
    head_ = (head_ + 1) % n;
    ring_[head_] = value;
    return ring_[(head_ + 1) % n];
  }

 private:
  std::vector<T> ring_;
  int head_ = 0;
};

}  // namespace stairlab
