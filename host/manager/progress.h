#pragma once
// What a user watching a frame sees: a progress bar on a terminal, plain lines in a log.
#include <string>

namespace bc {

class Progress {
 public:
  Progress(bool bar, bool lines, int total) : bar_(bar), lines_(lines), total_(total) {}
  void update(double t, int done, int busy, int agents);
  void finish(double t);

 private:
  bool bar_, lines_;
  int total_;
  double last_draw_ = -1;
  int last_line_decile_ = -1;
  int done_ = 0;
};

}  // namespace bc
