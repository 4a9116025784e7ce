// Plain-copy memory bandwidth (bench/RESULTS.md, "Distributed runs: strong scaling again"): the best
// of 10 memcpy calls of 400 MB, read + write counted, in GB/s. Run one alone and two at once to see
// whether two processes share the memory bandwidth:
//   g++ -O2 -o /tmp/copy_bandwidth bench/copy_bandwidth.cpp
//   /tmp/copy_bandwidth; /tmp/copy_bandwidth & /tmp/copy_bandwidth; wait
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

int main() {
  const std::size_t n = 50'000'000;  // doubles per array: 400 MB
  std::vector<double> a(n, 1.0), b(n, 0.0);
  double best = 0.0;
  for (int k = 0; k < 10; ++k) {
    const auto t = std::chrono::steady_clock::now();
    std::memcpy(b.data(), a.data(), n * sizeof(double));
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    best = std::max(best, 2.0 * sizeof(double) * double(n) / dt / 1e9);
  }
  std::printf("%.1f GB/s (check %g)\n", best, b[n / 2]);
}
