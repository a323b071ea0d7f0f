#include "host/manager/progress.h"

#include <cstdio>

namespace bc {

void Progress::update(double t, int done, int busy, int agents) {
  done_ = done;
  const double frac = total_ ? double(done) / total_ : 1.0;
  if (bar_ && t - last_draw_ >= 0.1) {
    last_draw_ = t;
    const int width = 30, filled = static_cast<int>(frac * width);
    const double eta = done > 0 ? t * (total_ - done) / done : 0;
    std::fprintf(stderr, "\r[%.*s%*s] %d/%d bricks  %d jobs on %d agents  ETA %.0f s ", filled,
                 "##############################", width - filled, "", done, total_, busy, agents, eta);
    std::fflush(stderr);
  }
  const int decile = static_cast<int>(frac * 10);
  if (lines_ && !bar_ && decile != last_line_decile_ && done > 0) {
    last_line_decile_ = decile;
    std::fprintf(stderr, "brickcast: %d/%d bricks composited after %.1f s (%d jobs on %d agents)\n", done, total_, t,
                 busy, agents);
  }
}

void Progress::finish(double t) {
  if (bar_)
    std::fprintf(stderr, "\r[##############################] %d/%d bricks in %.1f s%30s\n", done_, total_, t, "");
}

}  // namespace bc
