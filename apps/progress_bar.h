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
  void Update(int done, int total);
  void Finish();

 private:
  std::string label_, unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace d2tsc

#endif  // D2TSC_APPS_PROGRESS_BAR_H_
