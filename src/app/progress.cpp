#include "app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace sinter {

Progress::Progress(bool quiet, int every)
    : quiet_(quiet), tty_(isatty(fileno(stdout)) != 0), every_(every), t0_(std::chrono::steady_clock::now()) {}

void Progress::update(double f, long step, const std::string& text) {
  if (quiet_) return;
  f = std::clamp(f, 0.0, 1.0);
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double eta = f > 1e-6 ? el * (1 - f) / f : 0.0;
  if (tty_) {
    const int w = 30, k = int(f * w);
    std::printf("\r[%.*s%.*s] %5.1f%% step %ld %s ETA %.0f s   ", k, "##############################", w - k,
                "..............................", 100 * f, step, text.c_str(), eta);
    std::fflush(stdout);
    open_ = true;
  } else if (step % every_ == 0) {
    std::printf("step %ld  %5.1f%%  %s  elapsed %.1f s  ETA %.0f s\n", step, 100 * f, text.c_str(), el, eta);
    std::fflush(stdout);
  }
}

void Progress::finish() {
  if (open_) std::printf("\n");
  open_ = false;
}

}  // namespace sinter
