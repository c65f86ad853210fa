#include "apps/progress_bar.h"

#include <unistd.h>

#include <cstdio>

namespace d2tsc {

ProgressBar::ProgressBar(std::string label, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      enabled_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::Update(int done, int total, double fraction) {
  if (!enabled_ || total <= 0) return;
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_)
          .count();
  if (fraction < 0) fraction = static_cast<double>(done) / total;
  const double rate = s > 0 ? done / s : 0.0;
  const double eta = fraction > 0 ? s * (1.0 - fraction) / fraction : 0.0;
  const int width = 30;
  const int filled = static_cast<int>(width * fraction);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr,
               rate >= 10 ? "\r%s [%s] %d/%d %s  %.0f %s/s  ETA %.0f s   "
                          : "\r%s [%s] %d/%d %s  %.2f %s/s  ETA %.0f s   ",
               label_.c_str(), bar.c_str(), done, total, unit_.c_str(), rate,
               unit_.c_str(), eta);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace d2tsc
