#include "estimation/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace d2tsc {

std::string HtmlEscape(const std::string& t) {
  std::string out;
  for (char c : t) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string HtmlNumber(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

SvgPlot::SvgPlot(std::string title, std::string x_label, std::string y_label,
                 int width, int height)
    : title_(std::move(title)),
      x_label_(std::move(x_label)),
      y_label_(std::move(y_label)),
      width_(width),
      height_(height) {}

void SvgPlot::Line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::string& color, const std::string& label,
                   double width) {
  series_.push_back({Series::kLine, x, y, {}, color, label, width});
}
void SvgPlot::Band(const std::vector<double>& x, const std::vector<double>& lo,
                   const std::vector<double>& hi, const std::string& color,
                   const std::string& label) {
  series_.push_back({Series::kBand, x, lo, hi, color, label, 0});
}
void SvgPlot::Points(const std::vector<double>& x, const std::vector<double>& y,
                     const std::string& color, const std::string& label,
                     double radius) {
  series_.push_back({Series::kPoints, x, y, {}, color, label, radius});
}
void SvgPlot::Span(double x0, double x1, const std::string& color) {
  spans_.push_back({x0, x1});
  span_colors_.push_back(color);
}
void SvgPlot::HLine(double y, const std::string& color,
                    const std::string& label) {
  hlines_.push_back({y, color});
  hline_labels_.push_back(label);
}
void SvgPlot::Diagonal() { diagonal_ = true; }
void SvgPlot::ClockHours() { clock_hours_ = true; }

namespace {

// About five round tick values covering [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  const double span = hi - lo;
  if (!(span > 0)) return {lo};
  const double raw = span / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5   ? mag
                      : raw / mag < 3.5 ? 2 * mag
                      : raw / mag < 7.5 ? 5 * mag
                                        : 10 * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
    t.push_back(v);
  return t;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string Tick(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

// Whole hours every 1, 2, 3 or 6 h, about six of them over [lo, hi].
std::vector<double> HourTicks(double lo, double hi) {
  double step = 6;
  for (double s : {1.0, 2.0, 3.0})
    if ((hi - lo) / s <= 8) {
      step = s;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9; v += step)
    t.push_back(v);
  return t;
}

std::string Clock(double hours) {
  const int minutes = static_cast<int>(std::lround(hours * 60));
  char b[16];
  std::snprintf(b, sizeof b, "%02d:%02d", minutes / 60, minutes % 60);
  return b;
}

// A legend entry's swatch, 14 x 8 at (x, y) (top left).
std::string Swatch(int kind, const std::string& color, double width, double x,
                   double y) {
  std::ostringstream o;
  if (kind == 0)  // line
    o << "<line class=\"legend-swatch\" x1=\"" << x << "\" x2=\"" << x + 14
      << "\" y1=\"" << y + 4 << "\" y2=\"" << y + 4 << "\" stroke=\"" << color
      << "\" stroke-width=\"" << std::max(1.5, width) << "\"/>";
  else if (kind == 1)  // band
    o << "<rect class=\"legend-swatch\" x=\"" << x << "\" y=\"" << y
      << "\" width=\"14\" height=\"8\" "
      << "fill=\"" << color << "\" opacity=\"0.25\"/>";
  else if (kind == 2)  // points
    o << "<circle class=\"legend-swatch\" cx=\"" << x + 7 << "\" cy=\"" << y + 4
      << "\" r=\"2.5\" fill=\"" << color << "\"/>";
  else  // reference line
    o << "<line class=\"legend-swatch\" x1=\"" << x << "\" x2=\"" << x + 14
      << "\" y1=\"" << y + 4 << "\" y2=\"" << y + 4 << "\" stroke=\"" << color
      << "\" stroke-dasharray=\"4 2\"/>";
  return o.str();
}

}  // namespace

std::string SvgPlot::Render() const {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  auto grow = [&](const std::vector<double>& xs,
                  const std::vector<double>& ys) {
    for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      x0 = std::min(x0, xs[i]);
      x1 = std::max(x1, xs[i]);
      y0 = std::min(y0, ys[i]);
      y1 = std::max(y1, ys[i]);
    }
  };
  for (const Series& s : series_) {
    grow(s.x, s.y);
    if (s.kind == Series::kBand) grow(s.x, s.y2);
  }
  for (const auto& [y, c] : hlines_) y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  y0 = std::min(y0, 0.0);
  if (diagonal_) x0 = y0 = std::min(x0, y0), x1 = y1 = std::max(x1, y1);
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  // Legend entries (kind: 0 line, 1 band, 2 points, 3 reference line),
  // laid out in rows of the plot's width under the title.
  struct Entry {
    int kind;
    std::string color, label;
    double width;
  };
  std::vector<Entry> entries;
  for (const Series& sr : series_)
    if (!sr.label.empty())
      entries.push_back({sr.kind == Series::kLine   ? 0
                         : sr.kind == Series::kBand ? 1
                                                    : 2,
                         sr.color, sr.label, sr.size});
  for (size_t k = 0; k < hlines_.size(); ++k)
    if (!hline_labels_[k].empty())
      entries.push_back({3, hlines_[k].second, hline_labels_[k], 1.0});
  const double left = 56, right = 12, bottom = 40;
  // About 5.6 px per character at font-size 10.
  auto entry_width = [](const Entry& e) {
    return 20 + 5.6 * static_cast<double>(e.label.size()) + 12;
  };
  int legend_rows = entries.empty() ? 0 : 1;
  {
    double x = left;
    for (const Entry& e : entries) {
      if (x > left && x + entry_width(e) > width_ - right) {
        ++legend_rows;
        x = left;
      }
      x += entry_width(e);
    }
  }
  const double top = 26 + 14.0 * legend_rows;
  const double pw = width_ - left - right, ph = height_ - top - bottom;
  auto X = [&](double v) { return left + (v - x0) / (x1 - x0) * pw; };
  auto Y = [&](double v) { return top + ph - (v - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\""
    << width_ << "\" height=\"" << height_ << "\" viewBox=\"0 0 " << width_
    << ' ' << height_ << "\">"
    << "<text x=\"" << left
    << "\" y=\"16\" font-size=\"13\" font-weight=\"bold\">"
    << HtmlEscape(title_) << "</text>";
  for (size_t k = 0; k < spans_.size(); ++k) {
    const double a = std::max(x0, spans_[k].first),
                 b = std::min(x1, spans_[k].second);
    if (b > a)
      o << "<rect x=\"" << Num(X(a)) << "\" y=\"" << top << "\" width=\""
        << Num(X(b) - X(a)) << "\" height=\"" << ph << "\" fill=\""
        << span_colors_[k] << "\" opacity=\"0.15\"/>";
  }
  o << "<rect class=\"frame\" x=\"" << left << "\" y=\"" << top << "\" width=\""
    << pw << "\" height=\"" << ph << "\" fill=\"none\" stroke=\"#888\"/>";
  for (double t : clock_hours_ ? HourTicks(x0, x1) : Ticks(x0, x1))
    o << "<line x1=\"" << Num(X(t)) << "\" x2=\"" << Num(X(t)) << "\" y1=\""
      << top + ph << "\" y2=\"" << top + ph + 4
      << "\" stroke=\"#888\"/><text x=\"" << Num(X(t)) << "\" y=\""
      << top + ph + 16 << "\" font-size=\"10\" text-anchor=\"middle\">"
      << (clock_hours_ ? Clock(t) : Tick(t)) << "</text>";
  for (double t : Ticks(y0, y1))
    o << "<line x1=\"" << left - 4 << "\" x2=\"" << left + pw << "\" y1=\""
      << Num(Y(t)) << "\" y2=\"" << Num(Y(t))
      << "\" stroke=\"#eee\"/><text x=\"" << left - 6 << "\" y=\""
      << Num(Y(t) + 3) << "\" font-size=\"10\" text-anchor=\"end\">" << Tick(t)
      << "</text>";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height_ - 6
    << "\" font-size=\"11\" text-anchor=\"middle\">" << HtmlEscape(x_label_)
    << "</text>"
    << "<text transform=\"translate(12," << top + ph / 2
    << ") rotate(-90)\" font-size=\"11\" text-anchor=\"middle\">"
    << HtmlEscape(y_label_) << "</text>";
  if (diagonal_)
    o << "<line x1=\"" << Num(X(x0)) << "\" y1=\"" << Num(Y(x0)) << "\" x2=\""
      << Num(X(x1)) << "\" y2=\"" << Num(Y(x1))
      << "\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>";
  if (!entries.empty()) {
    o << "<g class=\"legend\">";
    double x = left, y = 22;
    for (const Entry& e : entries) {
      if (x > left && x + entry_width(e) > width_ - right) {
        x = left;
        y += 14;
      }
      o << Swatch(e.kind, e.color, e.width, x, y)
        << "<text class=\"legend-text\" x=\"" << x + 18 << "\" y=\"" << y + 8
        << "\" font-size=\"10\">" << HtmlEscape(e.label) << "</text>";
      x += entry_width(e);
    }
    o << "</g>";
  }
  for (const Series& s : series_) {
    if (s.kind == Series::kBand) {
      o << "<path d=\"";
      for (size_t i = 0; i < s.x.size(); ++i)
        o << (i ? 'L' : 'M') << Num(X(s.x[i])) << ',' << Num(Y(s.y2[i]));
      for (size_t i = s.x.size(); i-- > 0;)
        o << 'L' << Num(X(s.x[i])) << ',' << Num(Y(s.y[i]));
      o << "Z\" fill=\"" << s.color << "\" opacity=\"0.25\" stroke=\"none\"/>";
    } else if (s.kind == Series::kLine) {
      o << "<polyline fill=\"none\" stroke=\"" << s.color
        << "\" stroke-width=\"" << s.size << "\" points=\"";
      for (size_t i = 0; i < s.x.size(); ++i)
        if (std::isfinite(s.y[i]))
          o << Num(X(s.x[i])) << ',' << Num(Y(s.y[i])) << ' ';
      o << "\"/>";
    } else {
      for (size_t i = 0; i < s.x.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          o << "<circle cx=\"" << Num(X(s.x[i])) << "\" cy=\"" << Num(Y(s.y[i]))
            << "\" r=\"" << s.size << "\" fill=\"" << s.color
            << "\" opacity=\"0.6\"/>";
    }
  }
  for (size_t k = 0; k < hlines_.size(); ++k) {
    o << "<line x1=\"" << left << "\" x2=\"" << left + pw << "\" y1=\""
      << Num(Y(hlines_[k].first)) << "\" y2=\"" << Num(Y(hlines_[k].first))
      << "\" stroke=\"" << hlines_[k].second << "\" stroke-dasharray=\"6 3\"/>";
  }
  o << "</svg>";
  return o.str();
}

}  // namespace d2tsc
