#include "host/protocol/survey_check.h"

#include <cmath>
#include <limits>

namespace bc::protocol {

namespace {

SurveyCheck refused(std::string why) { return {std::nullopt, "survey result: " + std::move(why)}; }

std::uint64_t point_count(const Index3& dims) {
  std::uint64_t n = 1;
  for (std::int64_t d : dims) {
    if (d <= 0) return 0;
    if (n > std::numeric_limits<std::uint64_t>::max() / std::uint64_t(d))
      return std::numeric_limits<std::uint64_t>::max();
    n *= std::uint64_t(d);
  }
  return n;
}

bool valid_ranges(const std::vector<BrickValueRange>& ranges) {
  for (const BrickValueRange& r : ranges)
    if (std::isnan(r.lo) || std::isnan(r.hi) || (r.lo <= r.hi && !(std::isfinite(r.lo) && std::isfinite(r.hi))))
      return false;
  return true;
}

}  // namespace

SurveyCheck check_survey_result(const SurveyResult& m, std::span<const std::byte> ranges_frame,
                                std::span<const std::byte> histogram_frame, std::span<const std::byte> levels_frame,
                                const SurveyWants& wants, const BrickGrid& grid) {
  if (m.has_window != wants.window || m.has_ranges != wants.ranges || m.has_histogram != wants.histogram ||
      int(m.levels) != (wants.ranges ? wants.levels : 0))
    return refused("does not answer what was asked");
  if (!m.has_ranges && !ranges_frame.empty()) return refused("brick ranges that were not asked for");
  if (m.levels == 0 && !levels_frame.empty()) return refused("level ranges that were not asked for");
  if (!m.has_histogram && !histogram_frame.empty()) return refused("a histogram that was not asked for");
  SurveyAnswer a;
  if (m.has_window) {
    if (!(std::isfinite(m.lo) && std::isfinite(m.hi) && m.lo <= m.hi)) return refused("window is not finite lo <= hi");
    a.window = ValueRange{m.lo, m.hi};
  }
  if (m.has_ranges) {
    if (m.bricks != std::uint64_t(grid.brick_count()))
      return refused(std::to_string(m.bricks) + " brick ranges for " + std::to_string(grid.brick_count()) + " bricks");
    a.ranges = decode_ranges(ranges_frame.data(), ranges_frame.size(), m.bricks);
    if (!a.ranges) return refused("malformed brick ranges");
    if (!valid_ranges(*a.ranges)) return refused("a brick range is not finite lo <= hi (or empty)");
    // contract §13: `levels` more sets of as many, level 1 first.
    const std::size_t set_bytes = std::size_t(m.bricks) * kRangeBytes;
    if (levels_frame.size() != set_bytes * m.levels)
      return refused("level ranges of " + std::to_string(levels_frame.size()) + " bytes, not " +
                     std::to_string(set_bytes * m.levels) + " (" + std::to_string(m.levels) + " levels)");
    for (int l = 0; l < m.levels; ++l) {
      auto level = decode_ranges(levels_frame.data() + std::size_t(l) * set_bytes, set_bytes, m.bricks);
      if (!level || !valid_ranges(*level)) return refused("malformed ranges of level " + std::to_string(l + 1));
      a.level_ranges.push_back(std::move(*level));
    }
  }
  if (m.has_histogram) {
    a.histogram = decode_histogram(histogram_frame.data(), histogram_frame.size());
    if (!a.histogram)
      return refused("histogram of " + std::to_string(histogram_frame.size()) + " bytes, not " +
                     std::to_string(kHistogramBytes));
    if (const std::string why = histogram_problem(*a.histogram, point_count(grid.dims())); !why.empty())
      return refused(why);
    if (a.ranges) {
      const ValueRange w = window_of_ranges(*a.ranges);
      if (a.histogram->lo != w.lo || a.histogram->hi != w.hi)
        return refused("histogram range is not the brick ranges' finite range");
    }
  }
  return {std::move(a), {}};
}

}  // namespace bc::protocol
