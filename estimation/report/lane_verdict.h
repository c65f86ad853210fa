// LaneVerdict: the first answer an engineer needs from a labelled day, per
// lane: good, caution or do-not-use, with the reasons. It reads what the
// estimates say of themselves (fit status, convergence flags, queues beyond
// the camera range or the lane's storage, oversaturation) and, when truth is
// given, how well the lane's 90% intervals covered it.
#ifndef D2TSC_ESTIMATION_REPORT_LANE_VERDICT_H_
#define D2TSC_ESTIMATION_REPORT_LANE_VERDICT_H_

#include <string>
#include <vector>

#include "estimation/io/intersection.h"
#include "estimation/validation/validation.h"

namespace d2tsc {

struct LaneVerdictOptions {
  // Caution above these shares of the lane's lane-cycles.
  double caution_convergence_share = 0.5;  // R-hat or ESS flagged
  double caution_beyond_range_share = 0.1;
  double caution_oversaturated_share = 0.2;
  // Do not use above this share of lane-cycles flagged at_storage (the
  // median max queue within 20 m of the lane's storage: the queue spilled
  // into the upstream link, where the counts cannot see it).
  double unusable_storage_share = 0.05;
  // With truth: do not use when the lane's 90% intervals cover less than
  // this share of its true delays; caution outside [caution_cover_low,
  // caution_cover_high].
  double unusable_cover90 = 0.7;
  double caution_cover_low = 0.85, caution_cover_high = 0.97;
  void Validate() const;  // throws OptionError naming the field
};

struct LaneVerdict {
  std::string lane;
  int lane_cycles = 0;
  double delay_veh_h = 0.0;  // the day's estimated delay
  double convergence_share = 0.0, beyond_range_share = 0.0,
         oversaturated_share = 0.0, storage_share = 0.0;
  double cover90 = 0.0;  // NaN without truth
  std::string verdict;   // good | caution | do-not-use
  std::vector<std::string> reasons;
};

// One per signalized lane with fitted lane-cycles in `joined`;
// `with_truth`: its truth fields are real (a field audit has none).
std::vector<LaneVerdict> JudgeLanes(const Intersection& intersection,
                                    const ValidationResult& joined,
                                    bool with_truth,
                                    const LaneVerdictOptions& options);

// The report's first table.
std::string LaneVerdictHtml(const std::vector<LaneVerdict>& verdicts);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_REPORT_LANE_VERDICT_H_
