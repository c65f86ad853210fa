// AuditReport: one self-contained HTML file (inline SVG, no scripts, no
// network) for a traffic engineer to audit estimates against ground truth:
// the validation tables; per lane, estimated and true max queue and delay
// over the day with the credible band, and estimate-vs-truth scatters; per
// selected or worst lane-cycle, the observed 5-s counts with the fitted
// xi_t at the stored posterior means, the detection capacity and the
// red/green timing; and the table of flagged lane-cycles. Everything comes
// from the stored outputs: the report never re-samples.
#ifndef D2TSC_ESTIMATION_REPORT_AUDIT_REPORT_H_
#define D2TSC_ESTIMATION_REPORT_AUDIT_REPORT_H_

#include <optional>
#include <string>
#include <vector>

#include "estimation/io/intersection.h"
#include "estimation/validation/validation.h"

namespace d2tsc {

struct AuditReportOptions {
  // Lane-cycles drawn in detail besides the worst ones: "LANE@START_S".
  std::vector<std::string> cycles;
  // How many of the worst lane-cycles by absolute delay error to draw.
  int worst_cycles = 8;
  // Flagged lane-cycles listed in the table (most severe first).
  int max_flagged_rows = 300;
  // The lanes as the infer run fitted them (its --fd and FD overrides
  // applied); unset: truth_dir's intersection.json as it is.
  std::optional<Intersection> intersection;
  // The estimates' performance.csv, for the engineering section (empty:
  // none).
  std::string performance_csv;
  // Further summary sections, placed after the metrics and before the
  // per-lane detail, each a complete <section id="..."> element (for
  // example the FD calibration's).
  std::vector<std::string> extra_sections;
  void Validate() const;
};

// A complete self-contained HTML page with the report's style around `body`.
std::string HtmlReportPage(const std::string& title, const std::string& body);

// Writes the report to `path`; `truth_dir` supplies counts.csv and
// intersection.json.
void WriteAuditReport(const std::string& path, const ValidationResult& result,
                      const std::string& truth_dir,
                      const AuditReportOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_REPORT_AUDIT_REPORT_H_
