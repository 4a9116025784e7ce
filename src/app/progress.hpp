#pragma once
/// Progress display: a bar with ETA on a terminal, plain periodic lines otherwise.
#include <chrono>
#include <string>

namespace sinter {

/// Reports the fraction done of a long stage.
class Progress {
 public:
  Progress(bool quiet, int every);
  /// fraction in [0,1]; text = the current figures; step = the step counter.
  void update(double fraction, long step, const std::string& text);
  /// Ends the bar line (terminal) before other output.
  void finish();

 private:
  bool quiet_, tty_;
  int every_;
  bool open_ = false;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace sinter
