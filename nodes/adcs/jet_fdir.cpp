#include "nodes/adcs/jet_fdir.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::adcs {

JetFdir::JetFdir(const JetFdirParams& p) : p_(p) {
  if (p.jets > msg::kMaxThrusters) {
    throw std::invalid_argument("jet FDIR: " + std::to_string(p.jets) + " jets, at most " +
                                std::to_string(msg::kMaxThrusters));
  }
  if (p.persistence < 1 || p.persistence > kMaxWindow) {
    throw std::invalid_argument("jet FDIR: persistence must be in [1, " + std::to_string(kMaxWindow) + "], got " +
                                std::to_string(p.persistence));
  }
  last_tick_.fill(-2);
}

void JetFdir::isolate(std::size_t j) noexcept {
  if (j < p_.jets) isolated_[j] = true;
}

JetVerdict JetFdir::report(std::size_t j, int64_t tick, double delivered_s, double commanded_s) noexcept {
  if (j >= p_.jets || isolated_[j]) return JetVerdict::none;
  if (tick != last_tick_[j] + 1) {  // a gap (or the first report): the window starts again
    filled_[j] = 0;
    run_[j] = 0;
    in_episode_[j] = false;
  }
  last_tick_[j] = tick;
  const int n = p_.persistence;
  const auto slot = static_cast<std::size_t>(tick % n);
  delivered_[j][slot] = delivered_s;
  commanded_[j][slot] = commanded_s;
  filled_[j] = std::min(filled_[j] + 1, n);
  if (filled_[j] < n) return JetVerdict::none;
  double d = 0.0, c = 0.0;
  for (int i = 0; i < n; ++i) {
    d += delivered_[j][static_cast<std::size_t>(i)];
    c += commanded_[j][static_cast<std::size_t>(i)];
  }
  const double r = d - c;
  last_r_[j] = r;
  const bool symptom = std::abs(r) > std::max(p_.min_residual_s, p_.fraction * c);
  if (!symptom) {
    run_[j] = 0;
    in_episode_[j] = false;
    return JetVerdict::none;
  }
  ++symptoms_;
  if (++run_[j] < n || in_episode_[j]) return JetVerdict::none;
  in_episode_[j] = true;
  if (p_.isolable[j]) isolated_[j] = true;
  return r > 0.0 ? JetVerdict::more : JetVerdict::less;
}

}  // namespace hil::adcs
