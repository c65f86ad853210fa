// ProgressBar: a one-line bar with rate and ETA on stderr, drawn only when
// stderr is a terminal (batch logs stay clean).
#ifndef D2TSC_APPS_PROGRESS_BAR_H_
#define D2TSC_APPS_PROGRESS_BAR_H_

#include <chrono>
#include <string>

namespace d2tsc {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::string unit);
  // `fraction`: the share of the work done, when items differ in size
  // (the rate and ETA follow it); negative: done / total.
  void Update(int done, int total, double fraction = -1.0);
  void Finish();
  // Whether the bar is drawn (stderr is a terminal).
  bool enabled() const { return enabled_; }

 private:
  std::string label_, unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace d2tsc

#endif  // D2TSC_APPS_PROGRESS_BAR_H_
