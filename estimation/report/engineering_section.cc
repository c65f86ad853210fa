#include "estimation/report/engineering_section.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include "estimation/io/csv_reader.h"
#include "estimation/report/svg_plot.h"

namespace d2tsc {
namespace {

struct Row {
  std::string level, group, period, start_clock, end_clock, los;
  double start_s = 0, vehicles = 0, delay_veh_h = 0, control_delay = 0, v_c = 0,
         queue_p50 = 0, queue_p95 = 0, spillback = 0;
};

void Table(std::ostream& o, const std::vector<const Row*>& rows,
           const char* first_column, bool clock) {
  o << "<table><tr><th>" << first_column
    << "</th><th>vehicles</th><th>delay, veh h</th><th>control delay, "
       "s/veh</th><th>LOS</th><th>v/c</th><th>queue p50, m</th><th>queue "
       "p95, m</th><th>spillback</th></tr>";
  for (const Row* r : rows)
    o << "<tr><td class=l>"
      << (clock ? r->start_clock + "&ndash;" + r->end_clock
                : HtmlEscape(r->level + " " + r->group))
      << "</td><td>" << HtmlNumber(r->vehicles, 0) << "</td><td>"
      << HtmlNumber(r->delay_veh_h, 1) << "</td><td>"
      << HtmlNumber(r->control_delay, 1) << "</td><td>" << HtmlEscape(r->los)
      << "</td><td>" << HtmlNumber(r->v_c, 2) << "</td><td>"
      << HtmlNumber(r->queue_p50, 0) << "</td><td>"
      << HtmlNumber(r->queue_p95, 0) << "</td><td>"
      << (std::isfinite(r->spillback) ? HtmlNumber(100 * r->spillback, 1) + "%"
                                      : "&ndash;")
      << "</td></tr>";
  o << "</table>";
}

}  // namespace

std::string EngineeringSection(const std::string& path) {
  CsvReader csv(path);
  const char* names[] = {"level",
                         "group",
                         "period",
                         "start_s",
                         "start_clock",
                         "end_clock",
                         "vehicles",
                         "delay_veh_h",
                         "control_delay_s_veh",
                         "los",
                         "v_c",
                         "queue_p50_m",
                         "queue_p95_m",
                         "spillback_share"};
  int col[14];
  for (int i = 0; i < 14; ++i) col[i] = csv.ColumnIndex(names[i]);
  std::vector<Row> rows;
  while (csv.Next()) {
    Row r;
    r.level = csv.Text(col[0]);
    r.group = csv.Text(col[1]);
    r.period = csv.Text(col[2]);
    r.start_s = csv.Number(col[3]);
    r.start_clock = csv.Text(col[4]);
    r.end_clock = csv.Text(col[5]);
    r.vehicles = csv.Number(col[6]);
    r.delay_veh_h = csv.NumberOrNan(col[7]);
    r.control_delay = csv.NumberOrNan(col[8]);
    r.los = csv.Text(col[9]);
    r.v_c = csv.NumberOrNan(col[10]);
    r.queue_p50 = csv.NumberOrNan(col[11]);
    r.queue_p95 = csv.NumberOrNan(col[12]);
    r.spillback = csv.NumberOrNan(col[13]);
    rows.push_back(r);
  }
  std::vector<const Row*> day, hours;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>
      hourly;  // group -> (hour, control delay)
  for (const Row& r : rows) {
    if (r.period == "day" && r.level != "movement") day.push_back(&r);
    if (r.period == "60min" && r.level == "intersection") hours.push_back(&r);
    if (r.period == "60min" &&
        (r.level == "intersection" || r.level == "approach")) {
      auto& [t, d] = hourly[r.level == "intersection" ? "intersection"
                                                      : "approach " + r.group];
      t.push_back(r.start_s / 3600.0 + 0.5);
      d.push_back(r.control_delay);
    }
  }
  // The intersection first, then its approaches, then its lanes.
  auto rank = [](const Row* r) {
    return r->level == "intersection" ? 0 : r->level == "approach" ? 1 : 2;
  };
  std::stable_sort(day.begin(), day.end(), [&](const Row* a, const Row* b) {
    return rank(a) < rank(b);
  });
  std::ostringstream o;
  o << "<section id=\"engineering\"><h2>Engineering measures (HCM)</h2><p "
       "class=note>From the estimates' performance.csv: control delay per "
       "served vehicle, level of service from it and v/c, the 50th and "
       "95th-percentile max queue over the period's cycles (not a posterior "
       "quantile of one cycle), vehicle-hours of delay, and the share of "
       "cycles whose queue reached the lane's storage (spillback: queue and "
       "delay there are lower bounds). performance.csv also has every "
       "movement and 15-min period.</p><h3>The day</h3>";
  Table(o, day, "group", false);
  SvgPlot plot("Control delay by hour", "time of day", "s/veh", 620, 280);
  plot.ClockHours();
  const char* colors[] = {"#222222", "#3b6fb6", "#d24b2a",
                          "#2a9d4b", "#7b3fa0", "#e08a00"};
  int k = 0;
  for (const auto& [group, series] : hourly)
    plot.Line(series.first, series.second, colors[k++ % 6], group,
              group == "intersection" ? 2.0 : 1.0);
  o << "<h3>Hour by hour</h3>" << plot.Render();
  Table(o, hours, "hour (intersection)", true);
  o << "</section>";
  return o.str();
}

}  // namespace d2tsc
