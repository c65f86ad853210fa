#include "sumo/scenario.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <stdexcept>

#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/validation/synthetic_data.h"

namespace d2tsc {
namespace {

// Approach geometry: node position and the approaches to the left, ahead and
// right of a vehicle entering from it.
struct Approach {
  const char* name;
  double x, y;
  const char* left;
  const char* through;
  const char* right;
};
const Approach kApproaches[] = {
    {"N", 0, 1, "E", "S", "W"},
    {"E", 1, 0, "S", "W", "N"},
    {"S", 0, -1, "W", "N", "E"},
    {"W", -1, 0, "N", "E", "S"},
};

// Incoming lanes of each approach from the kerb (SUMO index 0) to the
// median, with the movements each lane allows.
struct LaneSpec {
  const char* id;
  const char* moves;  // l, t, r
  bool uncontrolled;
};
const std::map<std::string, std::vector<LaneSpec>> kLanes = {
    {"N",
     {{"N_TR", "tr", false},
      {"N_T2", "t", false},
      {"N_T1", "t", false},
      {"N_L", "l", false}}},
    {"S",
     {{"S_TR", "tr", false},
      {"S_T2", "t", false},
      {"S_T1", "t", false},
      {"S_L", "l", false}}},
    {"E",
     {{"E_TR", "tr", false},
      {"E_T2", "t", false},
      {"E_T1", "t", false},
      {"E_L2", "l", false},
      {"E_L1", "l", false}}},
    {"W",
     {{"W_R", "r", true},
      {"W_TR", "tr", false},
      {"W_T1", "t", false},
      {"W_L", "l", false}}},
};
constexpr int kOutLanes = 3;

}  // namespace

void ScenarioOptions::Validate() const {
  if (!(approach_length_m >= 450.0))
    throw OptionError("approach_length_m", "must be at least 450 m");
  if (!(speed_limit_m_s > 0.0))
    throw OptionError("speed_limit_m_s", "must be positive");
}

void DemandOptions::Validate() const {
  if (day < 0) throw OptionError("day", "must be >= 0");
  if (!(hours > 0.0)) throw OptionError("hours", "must be positive");
  if (!(demand_scale > 0.0))
    throw OptionError("demand_scale", "must be positive");
  if (!(noise >= 0.0)) throw OptionError("noise", "must be non-negative");
}

ScenarioLayout Layout(const Intersection& x) {
  ScenarioLayout layout;
  for (const Lane& lane : x.lanes) {
    const std::string approach = lane.id.substr(0, 1);
    const auto& specs = kLanes.at(approach);
    for (size_t i = 0; i < specs.size(); ++i)
      if (lane.id == specs[i].id)
        layout.lanes.push_back(
            {lane.id, approach + "_in_" + std::to_string(i)});
  }
  if (layout.lanes.size() != x.lanes.size())
    throw std::runtime_error(
        "intersection.json lanes do not match the SUMO scenario");
  return layout;
}

void BuildScenario(const ScenarioOptions& o, const std::string& dir) {
  o.Validate();
  std::filesystem::create_directories(dir);
  const double L = o.approach_length_m;
  {
    OutputFile n(dir + "/plain.nod.xml");
    n << "<nodes>\n  <node id=\"C\" x=\"0\" y=\"0\" type=\"traffic_light\" "
         "tl=\"C\"/>\n";
    for (const Approach& a : kApproaches)
      n << "  <node id=\"" << a.name << "\" x=\"" << a.x * L << "\" y=\""
        << a.y * L << "\" type=\"priority\"/>\n";
    n << "</nodes>\n";
    n.Commit();
  }
  {
    OutputFile e(dir + "/plain.edg.xml");
    e << "<edges>\n";
    for (const Approach& a : kApproaches) {
      e << "  <edge id=\"" << a.name << "_in\" from=\"" << a.name
        << "\" to=\"C\" numLanes=\"" << kLanes.at(a.name).size()
        << "\" speed=\"" << o.speed_limit_m_s << "\"/>\n";
      e << "  <edge id=\"" << a.name << "_out\" from=\"C\" to=\"" << a.name
        << "\" numLanes=\"" << kOutLanes << "\" speed=\"" << o.speed_limit_m_s
        << "\"/>\n";
    }
    e << "</edges>\n";
    e.Commit();
  }
  {
    OutputFile c(dir + "/plain.con.xml");
    c << "<connections>\n";
    for (const Approach& a : kApproaches) {
      const auto& specs = kLanes.at(a.name);
      for (size_t i = 0; i < specs.size(); ++i)
        for (const char* m = specs[i].moves; *m; ++m) {
          const char* to = *m == 'l' ? a.left : *m == 't' ? a.through : a.right;
          // Through lanes keep their lane; turns use the nearest out lanes.
          int to_lane = *m == 'r'   ? 0
                        : *m == 'l' ? kOutLanes - 1
                                    : std::min<int>(i, kOutLanes - 1);
          if (*m == 'l' && specs.size() == 5 && i == 3) to_lane = kOutLanes - 2;
          c << "  <connection from=\"" << a.name << "_in\" to=\"" << to
            << "_out\" fromLane=\"" << i << "\" toLane=\"" << to_lane << "\""
            << (specs[i].uncontrolled ? " uncontrolled=\"true\"" : "")
            << "/>\n";
        }
    }
    c << "</connections>\n";
    c.Commit();
  }
  const std::string cmd =
      "netconvert --node-files " + dir + "/plain.nod.xml --edge-files " + dir +
      "/plain.edg.xml --connection-files " + dir +
      "/plain.con.xml --no-turnarounds true --tls.default-type static"
      " --output-file " +
      dir +
      "/net.net.xml --no-warnings true"
      " > " +
      dir + "/netconvert.log 2>&1";
  if (std::system(cmd.c_str()) != 0)
    throw std::runtime_error("netconvert failed; see " + dir +
                             "/netconvert.log");
  Intersection x = FourArmIntersection();
  x.name = "sumo-4arm-17-lanes";
  // Queues cannot grow past where SUMO inserts vehicles: each lane's length
  // in the built network is its storage.
  std::ifstream net_in(dir + "/net.net.xml");
  const std::string net((std::istreambuf_iterator<char>(net_in)),
                        std::istreambuf_iterator<char>());
  const ScenarioLayout layout = Layout(x);
  for (size_t l = 0; l < x.lanes.size(); ++l) {
    const std::string tag = "<lane id=\"" + layout.lanes[l].sumo_lane + "\"";
    const size_t at = net.find(tag);
    const size_t len =
        at == std::string::npos ? std::string::npos : net.find("length=\"", at);
    if (len == std::string::npos || len > net.find('>', at))
      throw std::runtime_error("net.net.xml has no length for lane " +
                               layout.lanes[l].sumo_lane);
    x.lanes[l].storage_m = std::stod(net.substr(len + 8));
  }
  OutputFile json(dir + "/intersection.json");
  json << IntersectionToJson(x);
  json.Commit();
}

void WriteDemand(const DemandOptions& o, const std::string& path) {
  o.Validate();
  std::mt19937_64 rng(
      StreamSeed({o.seed, static_cast<std::uint64_t>(o.day), 0xde11ULL}));
  std::normal_distribution<double> normal;
  // Peak-hour vehicles per hour by approach and movement (left, through,
  // right) at profile 1. SUMO's drivers (sigma 0.5) discharge about
  // 1370 veh/h per lane, so at demand scale 1 the peak brings the critical
  // phases to capacity: under the balance controller, 6-10 h of day 0 has
  // 11% of lane-cycles whose queue outlasts the green and 3% whose queue
  // reaches the lane's upstream end (scale 0.8: 5% and 0%; 1.15: 22% and
  // 10%; 1.3: 33% and 19%). The first version had 1/0.7 of these flows,
  // past capacity for three hours of each peak.
  const std::map<std::string, std::array<double, 3>> peak = {
      {"N", {217, 1172, 189}},
      {"S", {200, 1085, 178}},
      {"E", {360, 868, 165}},
      {"W", {178, 585, 241}},
  };
  auto profile = [](double h) {
    auto bump = [&](double c, double w) {
      return std::exp(-std::pow((h - c) / w, 2));
    };
    return 0.12 + 0.95 * bump(8.0, 1.1) + 0.85 * bump(17.5, 1.4) +
           0.4 * bump(12.5, 2.5);
  };
  OutputFile r(path);
  r << "<routes>\n"
       "  <vType id=\"car\" length=\"5\" minGap=\"2.5\" accel=\"2.6\" "
       "decel=\"4.5\""
       " sigma=\"0.5\" speedFactor=\"normc(1,0.1,0.8,1.2)\"/>\n";
  for (const Approach& a : kApproaches) {
    const char* dest[3] = {a.left, a.through, a.right};
    for (int m = 0; m < 3; ++m)
      r << "  <route id=\"" << a.name << "_"
        << "ltr"[m] << "\" edges=\"" << a.name << "_in " << dest[m]
        << "_out\"/>\n";
  }
  const int hours = static_cast<int>(std::ceil(o.hours));
  for (int h = 0; h < hours; ++h) {
    const double end = std::min<double>(h + 1, o.hours) * 3600.0;
    for (const Approach& a : kApproaches)
      for (int m = 0; m < 3; ++m) {
        const double noise = std::exp(o.noise * normal(rng));
        const double vph =
            o.demand_scale * peak.at(a.name)[m] * profile(h + 0.5) * noise;
        r << "  <flow id=\"" << a.name << "_"
          << "ltr"[m] << "_" << h << "\" type=\"car\" route=\"" << a.name << "_"
          << "ltr"[m] << "\" begin=\"" << h * 3600 << "\" end=\"" << end
          << "\" probability=\"" << std::min(1.0, vph / 3600.0)
          << "\" departLane=\"best\" departSpeed=\"max\"/>\n";
      }
  }
  r << "</routes>\n";
  r.Commit();
}

}  // namespace d2tsc
