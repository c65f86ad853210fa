#include "estimation/report/svg_plot.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/svg_legend_check.h"

namespace d2tsc {
namespace {

using testing::LegendOffTheData;

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1))
    ++n;
  return n;
}

TEST(SvgPlotTest, LegendSitsAboveTheFrameAndWraps) {
  // Data filling the whole frame, up to its top right corner where the
  // legend used to sit.
  std::vector<double> x, y, lo, hi;
  for (int i = 0; i <= 24; ++i) {
    x.push_back(i);
    y.push_back(100.0 * i);
    lo.push_back(90.0 * i);
    hi.push_back(110.0 * i);
  }
  SvgPlot p("Max queue", "time of day", "m", 300, 260);
  p.ClockHours();
  p.Band(x, lo, hi, "#3b6fb6", "90% interval");
  p.Line(x, y, "#3b6fb6", "estimate (mean)");
  p.Points(x, y, "#d24b2a", "truth");
  p.HLine(150, "#777", "camera range");
  const std::string svg = p.Render();
  int plots = 0, legends = 0;
  EXPECT_EQ(LegendOffTheData(svg, &plots, &legends), "") << svg;
  EXPECT_EQ(plots, 1);
  EXPECT_EQ(legends, 1);
  // Four entries in 300 px wrap onto a second row.
  EXPECT_NE(svg.find("class=\"frame\" x=\"56\" y=\"54\""), std::string::npos)
      << svg.substr(0, 400);
  // Each swatch of its own kind: band box, line, dot, dashed line.
  EXPECT_EQ(Count(svg, "<rect class=\"legend-swatch\""), 1);
  EXPECT_EQ(Count(svg, "<circle class=\"legend-swatch\""), 1);
  EXPECT_EQ(Count(svg, "<line class=\"legend-swatch\""), 2);
  EXPECT_EQ(Count(svg, "stroke-dasharray=\"4 2\""), 1);
  EXPECT_EQ(Count(svg, "class=\"legend-text\""), 4);
  // Clock ticks: 24 h in 6 h steps.
  for (const char* t : {">00:00<", ">06:00<", ">12:00<", ">18:00<", ">24:00<"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
}

TEST(SvgPlotTest, CheckCatchesALegendOnTheData) {
  // The old layout: a legend entry inside the frame's top right corner.
  const std::string bad =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" "
      "width=\"560\" height=\"260\"><rect class=\"frame\" x=\"56\" y=\"26\" "
      "width=\"492\" height=\"194\" fill=\"none\"/><rect "
      "class=\"legend-swatch\" x=\"398\" y=\"32\" width=\"10\" "
      "height=\"8\"/><text class=\"legend-text\" x=\"412\" y=\"40\" "
      "font-size=\"10\">truth</text></svg>";
  int plots = 0, legends = 0;
  EXPECT_NE(LegendOffTheData(bad, &plots, &legends).find("below the frame"),
            std::string::npos);
  // And one running off the plot's right edge.
  std::string wide = bad;
  wide.replace(wide.find("y=\"32\""), 6, "y=\"2\"");
  wide.replace(wide.find("y=\"40\""), 6, "y=\"10\"");
  wide.replace(wide.find("x=\"412\""), 7, "x=\"555\"");
  EXPECT_NE(LegendOffTheData(wide, &plots, &legends).find("past the plot"),
            std::string::npos);
}

}  // namespace
}  // namespace d2tsc
