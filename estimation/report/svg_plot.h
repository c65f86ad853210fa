// SvgPlot: a small inline-SVG chart (lines, bands, points, spans, reference
// lines) with axes and ticks, for the self-contained HTML report: no
// scripts, no network. The legend sits in its own row between the title
// and the plotting frame (never on the data), each entry with a swatch of
// its own kind: a line, a shaded box, a dot or a dashed line. The frame is
// the <rect class="frame">, the legend's elements carry class
// "legend-swatch" or "legend-text", so a test can check their geometry.
#ifndef D2TSC_ESTIMATION_REPORT_SVG_PLOT_H_
#define D2TSC_ESTIMATION_REPORT_SVG_PLOT_H_

#include <string>
#include <vector>

namespace d2tsc {

class SvgPlot {
 public:
  SvgPlot(std::string title, std::string x_label, std::string y_label,
          int width = 560, int height = 260);

  void Line(const std::vector<double>& x, const std::vector<double>& y,
            const std::string& color, const std::string& label,
            double width = 1.5);
  // Shaded region between lo and hi.
  void Band(const std::vector<double>& x, const std::vector<double>& lo,
            const std::vector<double>& hi, const std::string& color,
            const std::string& label);
  void Points(const std::vector<double>& x, const std::vector<double>& y,
              const std::string& color, const std::string& label,
              double radius = 2.0);
  // Vertical shaded span [x0, x1] (for example a red interval).
  void Span(double x0, double x1, const std::string& color);
  // Horizontal reference line at y.
  void HLine(double y, const std::string& color, const std::string& label);
  // The y = x diagonal (for estimate-vs-truth scatters).
  void Diagonal();
  // x values are hours of the day: ticks on whole hours, labelled 06:00.
  void ClockHours();

  std::string Render() const;

 private:
  struct Series {
    enum Kind { kLine, kBand, kPoints } kind;
    std::vector<double> x, y, y2;
    std::string color, label;
    double size;
  };
  std::string title_, x_label_, y_label_;
  int width_, height_;
  std::vector<Series> series_;
  std::vector<std::pair<double, double>> spans_;
  std::vector<std::string> span_colors_;
  std::vector<std::pair<double, std::string>> hlines_;
  std::vector<std::string> hline_labels_;
  bool diagonal_ = false;
  bool clock_hours_ = false;
};

// Escapes &, <, > and quotes for HTML text and attributes.
std::string HtmlEscape(const std::string& text);
// v with `digits` fixed decimals for an HTML table; "&ndash;" when v is not
// finite.
std::string HtmlNumber(double v, int digits = 1);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_REPORT_SVG_PLOT_H_
