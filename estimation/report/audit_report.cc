#include "estimation/report/audit_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "estimation/engineering/performance_measures.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/io/csv_reader.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/output_file.h"
#include "estimation/model/newell_model.h"
#include "estimation/model/queue_model.h"
#include "estimation/report/engineering_section.h"
#include "estimation/report/lane_verdict.h"
#include "estimation/report/svg_plot.h"

namespace d2tsc {

void AuditReportOptions::Validate() const {
  if (worst_cycles < 0) throw OptionError("worst_cycles", "must be >= 0");
  if (max_flagged_rows < 0)
    throw OptionError("max_flagged_rows", "must be >= 0");
}

namespace {

const char kStyle[] =
    "body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:"
    "collapse;"
    "font-size:12px;margin:8px 0}td,th{border:1px solid #ccc;padding:2px "
    "6px;text-align:right}"
    "th{background:#f3f3f3}td.l{text-align:left}h2{border-bottom:1px solid "
    "#ccc}"
    ".row{display:flex;flex-wrap:wrap;gap:8px}.note{color:#555;font-size:12px}"
    // Printed, the report is its summary: verdicts, calibration, metrics.
    "@media print{body{margin:0}#lanes,#cycles,#flagged,nav{display:none}"
    "section{break-inside:avoid-page}table{font-size:10px}}";

void MetricsSection(std::ostream& o, const ValidationResult& r) {
  o << "<section id=\"metrics\"><h2>Validation metrics</h2><p "
       "class=\"note\">Lane-cycles fitted "
    << r.estimates_fitted << " (without a truth row: " << r.estimates_unmatched
    << "); flagged R-hat &gt; threshold "
    << HtmlNumber(100 * r.share_rhat_flagged) << "%, low ESS "
    << HtmlNumber(100 * r.share_ess_flagged)
    << "%. Regimes from the truth: oversaturated = the queue never cleared "
       "during the green; "
       "beyond_range = true max queue beyond the camera range. Naive = max "
       "count &times; jam "
       "spacing as the queue, the counts' area as the delay. c50/c90: share of "
       "truths inside the central 50% / 90% predictive intervals (the "
       "posterior's where there are none).</p>";
  o << "<table><tr><th>scope</th><th>group</th><th>quantity</th><th>estimator</"
       "th><th>n</th>"
       "<th>MAE</th><th>bias</th><th>R&sup2;</th><th>MAPE</th><th>c50</"
       "th><th>c90</th></tr>";
  for (const MetricRow& m : r.metrics)
    o << "<tr><td class=l>" << m.scope << "</td><td class=l>"
      << HtmlEscape(m.group) << "</td><td class=l>" << m.quantity
      << "</td><td class=l>" << m.estimator << "</td><td>" << m.m.n
      << "</td><td>" << HtmlNumber(m.m.mae) << "</td><td>"
      << HtmlNumber(m.m.bias) << "</td><td>" << HtmlNumber(m.m.r2, 3)
      << "</td><td>" << HtmlNumber(100 * m.m.mape) << "%</td><td>"
      << HtmlNumber(m.m.cover50, 3) << "</td><td>" << HtmlNumber(m.m.cover90, 3)
      << "</td></tr>";
  o << "</table></section>";
}

// What "worst" means: the largest delay error with truth, the largest
// delay without (a field audit).
double Badness(const JoinedLaneCycle& j, bool truth) {
  const double v = truth ? std::abs(j.delay - j.true_delay_veh_s) : j.delay;
  return std::isfinite(v) ? v : -1.0;  // NaN would break the sort's order
}

const MetricRow* FindRow(const ValidationResult& r, const std::string& scope,
                         const std::string& group, const std::string& quantity,
                         const std::string& estimator) {
  for (const MetricRow& m : r.metrics)
    if (m.scope == scope && m.group == group && m.quantity == quantity &&
        m.estimator == estimator)
      return &m;
  return nullptr;
}

// Values no traffic can produce, listed rather than left among the numbers:
// a queue past the lane's storage (the model caps it there, so one means a
// storage the estimates did not know), a negative or non-finite queue or
// delay, and a delay per vehicle past 15 minutes.
void ImplausibleValues(std::ostream& o, const ValidationResult& r,
                       const Intersection& x) {
  struct Finding {
    const JoinedLaneCycle* j;
    std::string what;
  };
  std::vector<Finding> found;
  for (const JoinedLaneCycle& j : r.lane_cycles) {
    const auto li = x.LaneIndex(j.lane);
    const double storage = li ? x.lanes[*li].storage_m : INFINITY;
    if (!std::isfinite(j.queue_m) || !std::isfinite(j.delay))
      found.push_back({&j, "a non-finite estimate"});
    else if (j.queue_m < 0 || j.delay < 0)
      found.push_back({&j, "a negative queue or delay"});
    else if (j.queue_m > storage + 1.0)
      found.push_back({&j, "max queue " + HtmlNumber(j.queue_m) +
                               " m past the lane's storage " +
                               HtmlNumber(storage) + " m"});
    else if (j.cycle_flow_veh >= 1 && j.delay / j.cycle_flow_veh > 900)
      found.push_back({&j, "delay " + HtmlNumber(j.delay / j.cycle_flow_veh) +
                               " s per vehicle"});
  }
  o << "<li>Implausible values: ";
  if (found.empty()) {
    o << "none (no queue past its lane's storage, no negative or "
         "non-finite estimate, no delay past 15 min per vehicle).</li>";
    return;
  }
  o << "<b>" << found.size() << " lane-cycles</b>";
  for (size_t k = 0; k < found.size() && k < 10; ++k)
    o << (k ? "; " : ": ") << HtmlEscape(found[k].j->lane) << " at "
      << ClockTime(found[k].j->start_s) << ", " << found[k].what;
  o << (found.size() > 10 ? "; &hellip;" : "") << ".</li>";
}

// What to trust on this day, from the overall rows: accuracy against the
// naive estimator and the 90% intervals against their nominal coverage.
void VerdictSection(std::ostream& o, const ValidationResult& r,
                    const Intersection& x) {
  o << "<section id=\"verdict\"><h2>Verdict</h2><ul>";
  if (!r.has_truth)
    o << "<li>No truth given (field data): accuracy and interval coverage "
         "cannot be judged on this day; ACCURACY.md gives them on simulated "
         "days. The lane verdicts below use the estimates' own "
         "diagnostics.</li>";
  // A coverage against issue 12's band [lo, hi]: -1 under, 0 inside, 1
  // over. Its standard error (rows in clusters: a lane's day, an hour of a
  // day) says whether a miss of the band could be chance; `note_chance`
  // writes that it could, after the caller's words.
  auto band = [](double c, double lo, double hi) {
    return c < lo ? -1 : c > hi ? 1 : 0;
  };
  auto note_chance = [&](double c, double se, double lo, double hi) {
    const double miss = c < lo ? lo - c : c - hi;
    if (band(c, lo, hi) != 0 && !std::isnan(se) && miss < 2.0 * se)
      o << ", though within twice its standard error of the "
        << std::lround(100 * lo) << "-" << std::lround(100 * hi) << "% band";
    o << ".";
  };
  auto judge = [&](const ErrorMetrics& e) {
    const double c90 = e.cover90, se = e.cover90_se;
    if (std::isnan(c90)) {
      o << "No intervals.";
      return;
    }
    o << "90% intervals cover " << HtmlNumber(100 * c90) << "% of the truths";
    if (!std::isnan(se))
      o << " (&plusmn; " << HtmlNumber(100 * se) << " points over "
        << e.clusters << " clusters)";
    const int at90 = band(c90, 0.85, 0.95);
    o << ": "
      << (at90 == 0  ? "calibrated"
          : at90 < 0 ? "<b>too narrow</b>, do not rely on them"
                     : "too wide (conservative)");
    note_chance(c90, se, 0.85, 0.95);
    // The 50% intervals against their 40-60% band: 90% intervals can cover
    // while the truths sit off their middle (a bias of a fraction of the
    // interval moves more truths out of the 50% than of the 90%).
    const double c50 = e.cover50, se50 = e.cover50_se;
    if (std::isnan(c50) || band(c50, 0.40, 0.60) == 0) return;
    o << " The 50% intervals cover " << HtmlNumber(100 * c50) << "%";
    if (!std::isnan(se50))
      o << " (&plusmn; " << HtmlNumber(100 * se50) << " points)";
    o << (c50 < 0.40 ? ": <b>too narrow at the centre</b> (the truths sit "
                       "off the middle of the intervals, as a bias puts them)"
                     : ": too wide at the centre");
    note_chance(c50, se50, 0.40, 0.60);
  };
  const char* names[] = {"max_queue_m", "delay_veh_s", "interval_delay_veh_s"};
  const char* titles[] = {"Max queue per lane-cycle", "Delay per lane-cycle",
                          "5-min total delay (the reward's)"};
  for (int i = 0; i < 3; ++i) {
    const MetricRow* m = FindRow(r, "overall", "all", names[i], "model");
    const MetricRow* n = FindRow(r, "overall", "all", names[i], "naive");
    if (!m || m->m.n == 0) continue;
    o << "<li><b>" << titles[i] << "</b>: MAPE " << HtmlNumber(100 * m->m.mape)
      << "% against the naive estimator's "
      << HtmlNumber(100 * (n ? n->m.mape : NAN)) << "% &mdash; "
      << (n && m->m.mape < n->m.mape ? "beats it" : "<b>does not beat it</b>")
      << ". ";
    judge(m->m);
    o << "</li>";
  }
  // The intervals holding a jam, apart: few of them, so the pooled row
  // can look calibrated while they are not.
  if (const MetricRow* m =
          FindRow(r, "regime", "jammed", "interval_delay_veh_s", "model");
      m && m->m.n > 0) {
    o << "<li><b>5-min totals of intervals holding a jam</b> (" << m->m.n
      << " intervals): ";
    judge(m->m);
    o << "</li>";
  }
  // Regimes where the model does not beat the naive estimator.
  for (const char* regime :
       {"undersaturated", "beyond_range", "oversaturated", "lane_end"}) {
    const MetricRow* m = FindRow(r, "regime", regime, "max_queue_m", "model");
    const MetricRow* n = FindRow(r, "regime", regime, "max_queue_m", "naive");
    if (m && n && m->m.n > 0 && !(m->m.mape < n->m.mape))
      o << "<li>Max queue, " << regime << " (" << m->m.n
        << " lane-cycles): the model's MAPE " << HtmlNumber(100 * m->m.mape)
        << "% does not beat the naive " << HtmlNumber(100 * n->m.mape)
        << "%.</li>";
  }
  o << "<li>Convergence: R-hat flagged on "
    << HtmlNumber(100 * r.share_rhat_flagged) << "% of lane-cycles, low ESS on "
    << HtmlNumber(100 * r.share_ess_flagged) << "%.</li>";
  ImplausibleValues(o, r, x);
  o << "</ul></section>";
}

// Coverage at 50/80/90/95% and the PIT histogram per quantity and regime.
void CalibrationSection(std::ostream& o, const ValidationResult& r) {
  o << "<section id=\"calibration\"><h2>Are the intervals honest?</h2><p "
       "class=note>Share of truths inside the central 50/80/90/95% "
       "predictive intervals (with the model's error), next to the "
       "posterior's own 50/90%; a calibrated row reads 0.50/0.80/0.90/0.95. "
       "PIT: the share of truths in each tenth of the predictive "
       "distribution, flat when calibrated; a U shape means too narrow, a "
       "hump too wide, a slope a bias.</p><table><tr><th>quantity</th>"
       "<th>group</th><th>n</th><th>c50</th><th>c80</th><th>c90</th>"
       "<th>c95</th><th>posterior c50</th><th>posterior c90</th>"
       "<th>PIT</th></tr>";
  for (const MetricRow& m : r.metrics) {
    if (m.estimator != "model" || (m.scope != "overall" && m.scope != "regime"))
      continue;
    o << "<tr><td class=l>" << m.quantity << "</td><td class=l>"
      << HtmlEscape(m.group) << "</td><td>" << m.m.n << "</td><td>"
      << HtmlNumber(m.m.cover50, 2) << "</td><td>" << HtmlNumber(m.m.cover80, 2)
      << "</td><td>" << HtmlNumber(m.m.cover90, 2) << "</td><td>"
      << HtmlNumber(m.m.cover95, 2) << "</td><td>"
      << HtmlNumber(m.m.posterior_cover50, 2) << "</td><td>"
      << HtmlNumber(m.m.posterior_cover90, 2) << "</td><td>";
    if (!m.m.pit.empty()) {
      // Ten bars, 0.1 (calibrated) at a third of the height.
      o << "<svg width=\"80\" height=\"24\">";
      for (int i = 0; i < 10; ++i) {
        const double h = std::min(24.0, 80.0 * m.m.pit[i]);
        o << "<rect x=\"" << 8 * i << "\" y=\"" << HtmlNumber(24 - h)
          << "\" width=\"7\" "
          << "height=\"" << HtmlNumber(h) << "\" fill=\"#4a7\"/>";
      }
      o << "<line x1=\"0\" x2=\"80\" y1=\"16\" y2=\"16\" stroke=\"#999\" "
           "stroke-dasharray=\"2\"/></svg>";
    }
    o << "</td></tr>";
  }
  o << "</table></section>";
}

const std::pair<const char*, const char*> kRegimeColors[] = {
    {"undersaturated", "#3b6fb6"},
    {"beyond_range", "#e08a00"},
    {"oversaturated", "#c0392b"},
    {"lane_end", "#7b3fa0"}};

void LaneSection(std::ostream& o, const ValidationResult& r,
                 const Intersection& x) {
  std::map<std::string, std::vector<const JoinedLaneCycle*>> by_lane;
  for (const JoinedLaneCycle& j : r.lane_cycles) by_lane[j.lane].push_back(&j);
  o << "<section id=\"lanes\"><h2>Per lane over the day</h2><p "
       "class=note>Lanes: ";
  for (const auto& [lane, rows] : by_lane)
    o << "<a href=\"#lane-" << HtmlEscape(lane) << "\">" << HtmlEscape(lane)
      << "</a> ";
  o << "</p>";
  for (const auto& [lane, rows] : by_lane) {
    std::vector<double> t, q, qlo, qhi, qt, d, dlo, dhi, dt;
    for (const JoinedLaneCycle* j : rows) {
      t.push_back(j->start_s / 3600.0);
      q.push_back(j->queue_m);
      qlo.push_back(j->queue_q05);
      qhi.push_back(j->queue_q95);
      qt.push_back(j->true_queue_m);
      d.push_back(j->delay);
      dlo.push_back(j->delay_q05);
      dhi.push_back(j->delay_q95);
      dt.push_back(j->true_delay_veh_s);
    }
    o << "<h3 id=\"lane-" << HtmlEscape(lane) << "\">Lane " << HtmlEscape(lane)
      << "</h3><div class=row>";
    SvgPlot pq("Max queue, " + lane, "time of day", "m");
    pq.ClockHours();
    pq.Band(t, qlo, qhi, "#3b6fb6", "90% interval");
    pq.Line(t, q, "#3b6fb6", "estimate (mean)", 1.0);
    if (r.has_truth) pq.Line(t, qt, "#d24b2a", "truth", 1.0);
    const auto li = x.LaneIndex(lane);
    pq.HLine(li ? x.lanes[*li].detection_range_m : 150, "#777", "camera range");
    if (li && std::isfinite(x.lanes[*li].storage_m))
      pq.HLine(x.lanes[*li].storage_m, "#7b3fa0", "storage (spillback above)");
    // Cycles whose queue reached the storage: lower bounds, marked.
    std::vector<double> st, sq_m;
    for (const JoinedLaneCycle* j : rows)
      if (FlagsFromNames(j->flags) & kFlagAtStorage) {
        st.push_back(j->start_s / 3600.0);
        sq_m.push_back(j->queue_m);
      }
    if (!st.empty())
      pq.Points(st, sq_m, "#7b3fa0", "at storage (lower bound)", 2.5);
    o << pq.Render();
    SvgPlot pd("Delay, " + lane, "time of day", "veh s per cycle");
    pd.ClockHours();
    pd.Band(t, dlo, dhi, "#3b6fb6", "90% interval");
    pd.Line(t, d, "#3b6fb6", "estimate (mean)", 1.0);
    if (r.has_truth) pd.Line(t, dt, "#d24b2a", "truth", 1.0);
    o << pd.Render();
    if (!r.has_truth) {
      o << "</div>";
      continue;
    }
    // Coloured by regime: the few jammed cycles are what an auditor looks
    // for, and in one colour they hide under the many light ones.
    SvgPlot sq("Max queue: estimate vs truth", "truth, m", "estimate, m", 340,
               290);
    SvgPlot sd("Delay: estimate vs truth", "truth, veh s", "estimate, veh s",
               340, 290);
    for (const auto& [regime, color] : kRegimeColors) {
      std::vector<double> a, b, c, e;
      for (const JoinedLaneCycle* j : rows) {
        if (j->regime != regime) continue;
        a.push_back(j->true_queue_m);
        b.push_back(j->queue_m);
        c.push_back(j->true_delay_veh_s);
        e.push_back(j->delay);
      }
      if (a.empty()) continue;
      sq.Points(a, b, color, regime, 1.5);
      sd.Points(c, e, color, regime, 1.5);
    }
    sq.Diagonal();
    sd.Diagonal();
    o << sq.Render() << sd.Render() << "</div>";
  }
  o << "</section>";
}

void CycleSection(std::ostream& o, const ValidationResult& r,
                  const Intersection& x, const std::string& truth_dir,
                  const AuditReportOptions& opt) {
  std::vector<const JoinedLaneCycle*> chosen;
  std::map<std::string, const JoinedLaneCycle*> by_key;
  for (const JoinedLaneCycle& j : r.lane_cycles)
    by_key[j.lane + "@" + FormatNumber(j.start_s)] = &j;
  for (const std::string& k : opt.cycles) {
    auto it = by_key.find(k);
    if (it == by_key.end())
      throw InputError("--cycle", 0, "", k,
                       "no fitted lane-cycle with this LANE@START_S");
    chosen.push_back(it->second);
  }
  std::vector<const JoinedLaneCycle*> order;
  for (const JoinedLaneCycle& j : r.lane_cycles) order.push_back(&j);
  std::sort(order.begin(), order.end(), [&](auto* a, auto* b) {
    return Badness(*a, r.has_truth) > Badness(*b, r.has_truth);
  });
  for (int k = 0; k < opt.worst_cycles && k < static_cast<int>(order.size());
       ++k)
    if (std::find(chosen.begin(), chosen.end(), order[k]) == chosen.end())
      chosen.push_back(order[k]);
  // Counts of the chosen lanes.
  std::map<std::string, std::vector<std::pair<double, double>>> counts;
  {
    std::map<std::string, int> wanted;
    for (const JoinedLaneCycle* j : chosen) wanted[j->lane] = 1;
    CsvReader csv(truth_dir + "/counts.csv");
    while (csv.Next())
      if (wanted.count(csv.Text(1)))
        counts[csv.Text(1)].push_back({csv.Number(0), csv.Number(2)});
  }
  o << "<section id=\"cycles\"><h2>Lane-cycles in detail</h2><p "
       "class=note>Selected with "
       "--cycle and the "
    << opt.worst_cycles
    << (r.has_truth ? " worst by absolute delay error"
                    : " with the largest delay (no truth)")
    << ". Red shading: the lane's effective red. "
       "Points: observed "
       "5-s counts; line: the modelled count xi_t at the posterior means "
       "of the stored estimates, with the lanes' FD as the infer run had "
       "it; dashed: the detection capacity N_cap.</p><div class=row>";
  for (const JoinedLaneCycle* j : chosen) {
    const auto li = x.LaneIndex(j->lane);
    if (!li) continue;
    const Lane& lane = x.lanes[*li];
    LaneCycle c;
    c.lane = *li;
    c.start_s = j->start_s;
    c.red_s = j->red_s;
    c.green_s = j->green_s;
    c.cycle_flow_veh = j->cycle_flow_veh;
    c.flow_complete = true;
    for (const auto& [t, n] : counts[j->lane])
      if (t >= c.start_s && t < c.end_s()) {
        c.t_s.push_back(t - c.start_s);
        c.count_veh.push_back(n);
      }
    if (c.t_s.empty()) continue;
    // xi_t at the posterior means, from the stored estimates: the report
    // never re-samples (the Newell model's chains also depend on the lane's
    // earlier cycles, so they could not be redrawn one cycle at a time).
    std::vector<double> grid, mid;
    if (j->residual_model) {
      const NewellModel m(NewellLaneOf(lane, NewellLane{}.halt_time_s),
                          {c.red_s, c.green_s, c.green_s},
                          {j->v_n, j->v_s, j->third});
      for (double t = 0; t <= c.cycle_s(); t += 1.0) {
        grid.push_back(t);
        mid.push_back(m.Count(t));
      }
    } else {
      const CycleGeometry g{c.red_s, c.green_s, std::max(0.0, c.cycle_flow_veh),
                            lane.capacity_veh(), lane.fd.starting_wave_time_s};
      const QueueModel m(g, {j->v_n, j->v_s, j->third});
      for (double t = 0; t <= c.cycle_s(); t += 1.0) {
        grid.push_back(t);
        mid.push_back(m.Count(t));
      }
    }
    SvgPlot p(j->lane + " at " + ClockTime(j->start_s) + " (" +
                  FormatNumber(j->start_s) + " s, " + j->regime + ")",
              "seconds from the start of red", "vehicles in range", 420, 260);
    p.Span(0, c.red_s, "#d22");
    p.Line(grid, mid, "#3b6fb6", "xi_t at the posterior means");
    p.Points(c.t_s, c.count_veh, "#222", "counts", 2.5);
    p.HLine(lane.capacity_veh(), "#777", "N_cap");
    o << "<figure>" << p.Render() << "<figcaption class=note>queue "
      << HtmlNumber(j->queue_m) << " m (truth " << HtmlNumber(j->true_queue_m)
      << "), delay " << HtmlNumber(j->delay) << " veh s (truth "
      << HtmlNumber(j->true_delay_veh_s)
      << "); flags: " << (j->flags.empty() ? "none" : HtmlEscape(j->flags))
      << "</figcaption></figure>";
  }
  o << "</div></section>";
}

void FlaggedSection(std::ostream& o, const ValidationResult& r, int max_rows) {
  std::vector<const JoinedLaneCycle*> rows;
  for (const JoinedLaneCycle& j : r.lane_cycles)
    if (!j.flags.empty()) rows.push_back(&j);
  std::stable_sort(rows.begin(), rows.end(), [&](auto* a, auto* b) {
    return Badness(*a, r.has_truth) > Badness(*b, r.has_truth);
  });
  o << "<section id=\"flagged\"><h2>Flagged lane-cycles</h2><p class=note>"
    << rows.size() << " flagged; the "
    << std::min<size_t>(rows.size(), max_rows)
    << (r.has_truth ? " with the largest delay error"
                    : " with the largest delay")
    << " are listed.</p><table><tr><th>lane</th><th>time</th><th>start, "
       "s</th>"
       "<th>regime</th><th>flags</th><th>queue, m</th><th>true "
       "queue</th><th>delay, veh s</th>"
       "<th>true delay</th></tr>";
  for (size_t k = 0; k < rows.size() && static_cast<int>(k) < max_rows; ++k) {
    const JoinedLaneCycle& j = *rows[k];
    o << "<tr><td class=l>" << HtmlEscape(j.lane) << "</td><td>"
      << ClockTime(j.start_s) << "</td><td>" << FormatNumber(j.start_s)
      << "</td><td class=l>" << j.regime << "</td><td class=l>"
      << HtmlEscape(j.flags) << "</td><td>" << HtmlNumber(j.queue_m)
      << "</td><td>" << HtmlNumber(j.true_queue_m) << "</td><td>"
      << HtmlNumber(j.delay) << "</td><td>" << HtmlNumber(j.true_delay_veh_s)
      << "</td></tr>";
  }
  o << "</table></section>";
}

}  // namespace

void WriteAuditReport(const std::string& path, const ValidationResult& r,
                      const std::string& truth_dir,
                      const AuditReportOptions& opt) {
  opt.Validate();
  const Intersection x =
      opt.intersection ? *opt.intersection
                       : ReadIntersection(truth_dir + "/intersection.json");
  std::ostringstream o;
  o << "<h1>D2TSC audit report</h1><p class=note>d2tsc " << D2TSC_VERSION
    << (r.has_truth ? "; truth: " + HtmlEscape(truth_dir)
                    : "; field data, no truth: " + HtmlEscape(truth_dir))
    << ".</p><nav class=note>Sections: <a href=\"#verdict\">verdict</a>, <a "
       "href=\"#lane_verdicts\">lanes to use</a>, "
    << (opt.performance_csv.empty()
            ? ""
            : "<a href=\"#engineering\">engineering measures</a>, ")
    << (r.has_truth ? "<a href=\"#calibration\">intervals</a>, <a "
                      "href=\"#metrics\">metrics</a>, "
                    : "")
    << (opt.extra_sections.empty()
            ? ""
            : "<a href=\"#fd_calibration\">FD calibration</a>, ")
    << "<a href=\"#lanes\">lanes</a>, "
       "<a href=\"#cycles\">lane-cycles</a>, <a "
       "href=\"#flagged\">flagged</a>"
    << ". Printed, the report keeps its summary (verdicts, intervals, "
       "metrics, calibration) and leaves out the plots.</nav>";
  VerdictSection(o, r, x);
  o << "<section id=\"lane_verdicts\"><h2>Can I use each lane?</h2><p "
       "class=note>good: nothing found against the lane's estimates; "
       "caution: read them with the reasons given; do-not-use: they do not "
       "describe the lane's traffic (spillback past its storage, or "
       "intervals that miss the truth).</p>"
    << LaneVerdictHtml(JudgeLanes(x, r, r.has_truth, LaneVerdictOptions{}))
    << "</section>";
  if (!opt.performance_csv.empty())
    o << EngineeringSection(opt.performance_csv);
  if (r.has_truth) {
    CalibrationSection(o, r);
    MetricsSection(o, r);
  }
  // The summary sections (the FD calibration's) before the detail.
  for (const std::string& section : opt.extra_sections) o << section;
  LaneSection(o, r, x);
  CycleSection(o, r, x, truth_dir, opt);
  FlaggedSection(o, r, opt.max_flagged_rows);
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << HtmlReportPage("D2TSC audit report", o.str());
  file.Commit();
}

std::string HtmlReportPage(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html><html lang=\"en\"><head><meta "
         "charset=\"utf-8\"><title>" +
         HtmlEscape(title) + "</title><style>" + kStyle +
         "</style></head><body>" + body + "</body></html>\n";
}

}  // namespace d2tsc
