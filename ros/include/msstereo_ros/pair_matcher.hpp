// Pairing of RGB and NIR frames by timestamp, free of ROS so it can be tested alone. Exact mode
// pairs equal stamps only; approximate mode pairs the closest frames within a tolerance. The
// matcher also explains, when no pair has matched for a while, why (one side silent, or the
// stamps too far apart), because "no output" is the most common failure of a stereo node.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <string>
#include <utility>

namespace msstereo_ros {

enum class Side { kRgb, kNir };

/// Frames of type T (e.g. an image message pointer) with stamps in seconds.
template <typename T>
class PairMatcher {
 public:
  struct Pair {
    T rgb, nir;
    double rgb_stamp = 0, nir_stamp = 0;
  };

  /// `tolerance_s` < 0 selects exact matching; `depth` frames per side are kept waiting.
  PairMatcher(double tolerance_s, std::size_t depth) : tolerance_(tolerance_s), depth_(depth) {}

  /// Adds a frame that arrived at wall time `now_s`; returns a pair when it completes one. Frames
  /// of either side older than the paired ones are discarded (counted in unmatched()).
  std::optional<Pair> add(Side side, T frame, double stamp, double now_s) {
    Queue& mine = side == Side::kRgb ? rgb_ : nir_;
    Queue& other = side == Side::kRgb ? nir_ : rgb_;
    (side == Side::kRgb ? last_rgb_ : last_nir_) = Seen{stamp, now_s, true};
    int best = -1;
    double best_dt = 0;
    for (std::size_t i = 0; i < other.size(); ++i) {
      const double dt = std::abs(other[i].second - stamp);
      if ((tolerance_ < 0 ? dt == 0 : dt <= tolerance_) && (best < 0 || dt < best_dt)) {
        best = static_cast<int>(i);
        best_dt = dt;
      }
    }
    if (best < 0) {
      mine.emplace_back(std::move(frame), stamp);
      if (mine.size() > depth_) {
        mine.pop_front();
        ++unmatched_;
      }
      return std::nullopt;
    }
    Pair p;
    T partner = std::move(other[best].first);
    const double partner_stamp = other[best].second;
    unmatched_ += best;  // older frames of the other side can no longer pair
    other.erase(other.begin(), other.begin() + best + 1);
    while (!mine.empty() && mine.front().second <= stamp) {
      mine.pop_front();
      ++unmatched_;
    }
    if (side == Side::kRgb) {
      p = Pair{std::move(frame), std::move(partner), stamp, partner_stamp};
    } else {
      p = Pair{std::move(partner), std::move(frame), partner_stamp, stamp};
    }
    last_pair_wall_ = now_s;
    return p;
  }

  /// Frames discarded without a partner so far.
  std::size_t unmatched() const { return unmatched_; }

  /// Empty while pairs are matching; otherwise, once no pair has matched for `after_s` seconds
  /// (counted from `start_s`, the node's start, before the first pair), the reason in words.
  std::string whyNoPair(double now_s, double start_s, double after_s) const {
    const double since = std::max(last_pair_wall_, start_s);
    if (now_s - since < after_s) return "";
    const std::string span = seconds(now_s - since);
    auto silent = [&](const Seen& s) { return !s.seen || now_s - s.wall > after_s; };
    const bool rgb_silent = silent(last_rgb_), nir_silent = silent(last_nir_);
    if (rgb_silent && nir_silent) return "no pair for " + span + ": no image on either topic";
    if (rgb_silent) return "no pair for " + span + ": the RGB image topic is silent";
    if (nir_silent) return "no pair for " + span + ": the NIR image topic is silent";
    const double dt = last_rgb_.stamp - last_nir_.stamp;
    return "no pair for " + span + ": stamps too far apart (last RGB " + seconds(last_rgb_.stamp) +
           ", last NIR " + seconds(last_nir_.stamp) + ", difference " + seconds(dt) + "; " +
           (tolerance_ < 0 ? std::string("exact sync needs equal stamps")
                           : "tolerance " + seconds(tolerance_)) +
           ")";
  }

 private:
  using Queue = std::deque<std::pair<T, double>>;
  struct Seen {
    double stamp = 0, wall = 0;
    bool seen = false;
  };
  static std::string seconds(double s) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.3f s", s);
    return buf;
  }

  double tolerance_;
  std::size_t depth_;
  Queue rgb_, nir_;
  Seen last_rgb_, last_nir_;
  double last_pair_wall_ = -1e300;
  std::size_t unmatched_ = 0;
};

}  // namespace msstereo_ros
