#include "estimation/report/lane_verdict.h"

#include <cmath>
#include <map>
#include <sstream>

#include "estimation/io/input_error.h"
#include "estimation/report/svg_plot.h"

namespace d2tsc {
namespace {

std::string Percent(double share) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(0);
  s << 100 * share << "%";
  return s.str();
}

}  // namespace

void LaneVerdictOptions::Validate() const {
  for (double v : {caution_convergence_share, caution_beyond_range_share,
                   caution_oversaturated_share, unusable_storage_share,
                   unusable_cover90, caution_cover_low, caution_cover_high})
    if (!(v >= 0 && v <= 1))
      throw OptionError("LaneVerdictOptions", "shares must be in [0, 1]");
  if (!(caution_cover_low <= caution_cover_high))
    throw OptionError("caution_cover_low", "must be <= caution_cover_high");
}

std::vector<LaneVerdict> JudgeLanes(const Intersection& x,
                                    const ValidationResult& r, bool with_truth,
                                    const LaneVerdictOptions& o) {
  o.Validate();
  struct Sums {
    int n = 0, convergence = 0, beyond = 0, over = 0, storage = 0, covered = 0,
        with_interval = 0;
    double delay = 0.0;
  };
  std::map<std::string, Sums> by_lane;
  for (const JoinedLaneCycle& j : r.lane_cycles) {
    Sums& s = by_lane[j.lane];
    ++s.n;
    s.delay += j.delay;
    s.convergence += j.flags.find("rhat") != std::string::npos ||
                     j.flags.find("low_ess") != std::string::npos;
    s.beyond += j.flags.find("beyond_range") != std::string::npos;
    s.over += j.flags.find("oversaturated") != std::string::npos;
    // The estimate's own at_storage flag (its queue is capped at the
    // storage, so never past it), or a queue past the storage in estimates
    // written before the flag.
    const auto lane = x.LaneIndex(j.lane);
    s.storage += j.flags.find("at_storage") != std::string::npos ||
                 (lane && std::isfinite(x.lanes[*lane].storage_m) &&
                  j.queue_m > x.lanes[*lane].storage_m);
    const double lo =
        j.delay_predictive.valid ? j.delay_predictive.at(0.05) : j.delay_q05;
    const double hi =
        j.delay_predictive.valid ? j.delay_predictive.at(0.95) : j.delay_q95;
    if (std::isfinite(lo) && std::isfinite(hi)) {
      ++s.with_interval;
      s.covered += lo <= j.true_delay_veh_s && j.true_delay_veh_s <= hi;
    }
  }
  std::vector<LaneVerdict> out;
  for (const Lane& lane : x.lanes) {
    auto it = by_lane.find(lane.id);
    if (!lane.signalized || it == by_lane.end()) continue;
    const Sums& s = it->second;
    LaneVerdict v;
    v.lane = lane.id;
    v.lane_cycles = s.n;
    v.delay_veh_h = s.delay / 3600.0;
    v.convergence_share = static_cast<double>(s.convergence) / s.n;
    v.beyond_range_share = static_cast<double>(s.beyond) / s.n;
    v.oversaturated_share = static_cast<double>(s.over) / s.n;
    v.storage_share = static_cast<double>(s.storage) / s.n;
    v.cover90 = with_truth && s.with_interval
                    ? static_cast<double>(s.covered) / s.with_interval
                    : NAN;
    bool unusable = false, caution = false;
    if (v.storage_share > o.unusable_storage_share) {
      unusable = true;
      v.reasons.push_back(Percent(v.storage_share) +
                          " of cycles queue to the lane's storage "
                          "(spillback upstream; queue and delay are lower "
                          "bounds there)");
    }
    if (!std::isnan(v.cover90) && v.cover90 < o.unusable_cover90) {
      unusable = true;
      v.reasons.push_back("90% intervals cover only " + Percent(v.cover90) +
                          " of the true delays");
    } else if (!std::isnan(v.cover90) && (v.cover90 < o.caution_cover_low ||
                                          v.cover90 > o.caution_cover_high)) {
      caution = true;
      v.reasons.push_back("90% intervals cover " + Percent(v.cover90) +
                          " of the true delays");
    }
    if (v.convergence_share > o.caution_convergence_share) {
      caution = true;
      v.reasons.push_back("convergence flagged on " +
                          Percent(v.convergence_share) + " of cycles");
    }
    if (v.beyond_range_share > o.caution_beyond_range_share) {
      caution = true;
      v.reasons.push_back("queue beyond the camera range on " +
                          Percent(v.beyond_range_share) + " of cycles");
    }
    if (v.oversaturated_share > o.caution_oversaturated_share) {
      caution = true;
      v.reasons.push_back("oversaturated on " + Percent(v.oversaturated_share) +
                          " of cycles");
    }
    v.verdict = unusable ? "do-not-use" : caution ? "caution" : "good";
    out.push_back(v);
  }
  return out;
}

std::string LaneVerdictHtml(const std::vector<LaneVerdict>& verdicts) {
  std::ostringstream o;
  o << "<table><tr><th>lane</th><th>verdict</th><th>lane-cycles</th>"
       "<th>delay, veh h</th><th>convergence flagged</th><th>beyond "
       "range</th><th>oversaturated</th><th>at storage</th><th>90% "
       "coverage (truth)</th><th>why</th></tr>";
  double total = 0.0;
  for (const LaneVerdict& v : verdicts) {
    total += v.delay_veh_h;
    const char* colour = v.verdict == "good"      ? "#dfd"
                         : v.verdict == "caution" ? "#ffd"
                                                  : "#fdd";
    std::string why;
    for (const std::string& r : v.reasons) why += (why.empty() ? "" : "; ") + r;
    std::ostringstream h;
    h.setf(std::ios::fixed);
    h.precision(1);
    h << v.delay_veh_h;
    o << "<tr><td class=l>" << HtmlEscape(v.lane) << "</td><td class=l "
      << "style=\"background:" << colour << "\">" << v.verdict << "</td><td>"
      << v.lane_cycles << "</td><td>" << h.str() << "</td><td>"
      << Percent(v.convergence_share) << "</td><td>"
      << Percent(v.beyond_range_share) << "</td><td>"
      << Percent(v.oversaturated_share) << "</td><td>"
      << Percent(v.storage_share) << "</td><td>"
      << (std::isnan(v.cover90) ? "&ndash;" : Percent(v.cover90))
      << "</td><td class=l>" << HtmlEscape(why.empty() ? "-" : why)
      << "</td></tr>";
  }
  std::ostringstream t;
  t.setf(std::ios::fixed);
  t.precision(1);
  t << total;
  o << "<tr><td class=l><b>all</b></td><td></td><td></td><td><b>" << t.str()
    << "</b></td><td colspan=6></td></tr></table>";
  return o.str();
}

}  // namespace d2tsc
