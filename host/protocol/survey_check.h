#pragma once
// The manager's checks of a survey answer (docs/protocol.md, "What the manager checks"), in one
// place for the manager and the fuzz harness that drives them (tests/fuzz/survey_result.cpp).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/protocol/messages.h"
#include "host/volume/brick_grid.h"

namespace bc::protocol {

struct SurveyWants {
  bool window = false, ranges = false, histogram = false;
  int levels = 0;  // contract §13: the ranges of pyramid levels 1 .. levels too (with `ranges`)
};

struct SurveyAnswer {
  std::optional<ValueRange> window;
  std::optional<std::vector<BrickValueRange>> ranges;
  std::optional<ValueHistogram> histogram;
  std::vector<std::vector<BrickValueRange>> level_ranges;  // [l - 1]: level l
};

struct SurveyCheck {
  std::optional<SurveyAnswer> answer;  // empty: refused, and `error` says why
  std::string error;
};

// `ranges_frame`, `histogram_frame` and `levels_frame` are the message's three payload frames.
// Accepted only when it gives exactly what was wanted: a finite window lo <= hi; one range per
// brick of `grid`, each finite lo <= hi or empty, and as many for each level wanted; a histogram
// of at most the grid's points whose range is the ranges' finite range when both are given; a
// frame not asked for is empty.
SurveyCheck check_survey_result(const SurveyResult& m, std::span<const std::byte> ranges_frame,
                                std::span<const std::byte> histogram_frame, std::span<const std::byte> levels_frame,
                                const SurveyWants& wants, const BrickGrid& grid);

}  // namespace bc::protocol
