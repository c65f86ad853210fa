// Test helper: checks, on the SVG geometry, that every plot's legend lies
// outside its plotting frame (above it) and inside the plot's width, so no
// legend covers data. Reads the markup SvgPlot writes, before or after a
// browser's DOM round trip (--dump-dom keeps attribute order and quoting).
#ifndef D2TSC_TESTS_SVG_LEGEND_CHECK_H_
#define D2TSC_TESTS_SVG_LEGEND_CHECK_H_

#include <algorithm>
#include <map>
#include <regex>
#include <string>

namespace d2tsc {
namespace testing {

inline std::map<std::string, double> SvgNumbers(const std::string& attrs) {
  static const std::regex kAttr("([a-z0-9-]+)=\"(-?[0-9.]+)\"");
  std::map<std::string, double> out;
  for (std::sregex_iterator it(attrs.begin(), attrs.end(), kAttr), end;
       it != end; ++it)
    out[(*it)[1]] = std::stod((*it)[2]);
  return out;
}

// "" when every <svg class="plot"> in `html` passes; otherwise what the
// first one that does not has wrong. `plots` counts the plots checked and
// `legends` those with a legend.
inline std::string LegendOffTheData(const std::string& html, int* plots,
                                    int* legends) {
  static const std::regex kFrame("<rect class=\"frame\"([^>]*)>");
  static const std::regex kItem(
      "<(line|rect|circle|text) class=\"legend-(swatch|text)\"([^>]*)>"
      "([^<]*)");
  *plots = *legends = 0;
  for (size_t p = html.find("<svg"); p != std::string::npos;
       p = html.find("<svg", p + 1)) {
    const size_t end = html.find("</svg>", p);
    const size_t open_end = html.find('>', p);
    if (end == std::string::npos || open_end == std::string::npos)
      return "unterminated <svg> at " + std::to_string(p);
    const std::string open = html.substr(p, open_end - p);
    if (open.find("class=\"plot\"") == std::string::npos) continue;
    const std::string svg = html.substr(p, end - p);
    ++*plots;
    std::smatch frame;
    if (!std::regex_search(svg, frame, kFrame))
      return "a plot without a frame: " + svg.substr(0, 200);
    const auto f = SvgNumbers(frame[1]);
    const double width = SvgNumbers(open)["width"];
    bool any = false;
    for (std::sregex_iterator it(svg.begin(), svg.end(), kItem), stop;
         it != stop; ++it) {
      any = true;
      const std::string kind = (*it)[1];
      auto a = SvgNumbers((*it)[3]);
      double bottom = 0, right = 0;
      if (kind == "line") {
        bottom = std::max(a["y1"], a["y2"]);
        right = std::max(a["x1"], a["x2"]);
      } else if (kind == "rect") {
        bottom = a["y"] + a["height"];
        right = a["x"] + a["width"];
      } else if (kind == "circle") {
        bottom = a["cy"] + a["r"];
        right = a["cx"] + a["r"];
      } else {  // text: baseline at y, about 0.6 em per character
        bottom = a["y"] + 0.25 * a["font-size"];
        right = a["x"] + 0.6 * a["font-size"] * (*it)[4].length();
      }
      if (bottom > f.at("y"))
        return "legend item reaches y " + std::to_string(bottom) +
               " below the frame's top " + std::to_string(f.at("y")) + ": " +
               it->str() + " in " + svg.substr(0, 160);
      if (right > width)
        return "legend item reaches x " + std::to_string(right) +
               " past the plot's width " + std::to_string(width) + ": " +
               it->str();
    }
    *legends += any;
  }
  return "";
}

}  // namespace testing
}  // namespace d2tsc

#endif  // D2TSC_TESTS_SVG_LEGEND_CHECK_H_
