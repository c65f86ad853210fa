#include "sumo/net_intersection.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"

namespace d2tsc {

void NetIntersectionOptions::Validate() const {
  if (net_path.empty()) throw OptionError("net_path", "must be given");
  if (tls_id.empty()) throw OptionError("tls_id", "must be given");
  if (!(detection_range_m > 0))
    throw OptionError("detection_range_m", "must be positive");
  if (!(jam_spacing_m > 0))
    throw OptionError("jam_spacing_m", "must be positive");
  if (!(starting_wave_speed_m_s > 0))
    throw OptionError("starting_wave_speed_m_s", "must be positive");
}

std::string NetIntersectionSummary::ToString() const {
  std::ostringstream s;
  s << incoming_lanes << " incoming lanes, " << described << " described ("
    << signalized << " signalized), " << green_phases << " green phases, cycle "
    << cycle_s << " s";
  if (!problems.empty()) {
    s << "; not described or approximated:";
    for (const std::string& p : problems) s << "\n  - " << p;
  }
  return s.str();
}

namespace {

// The compass side traffic on `lane` comes from: the reverse of its heading
// where it meets the junction.
std::string ApproachSide(const std::string& lane) {
  const auto shape = libsumo::Lane::getShape(lane).value;
  if (shape.size() < 2) return "X";
  const double dx = shape.back().x - shape[shape.size() - 2].x,
               dy = shape.back().y - shape[shape.size() - 2].y;
  if (std::abs(dy) >= std::abs(dx)) return dy < 0 ? "N" : "S";
  return dx < 0 ? "E" : "W";
}

// Movement and its code in the lane id, from the lane's connections.
std::pair<std::string, std::string> Movement(const std::string& lane) {
  bool l = false, s = false, r = false;
  for (const libsumo::TraCIConnection& c : libsumo::Lane::getLinks(lane)) {
    const std::string& d = c.direction;
    l |= d == "l" || d == "L" || d == "t";
    s |= d == "s";
    r |= d == "r" || d == "R";
  }
  if (l && s && r) return {"left_through_right", "LTR"};
  if (l && s) return {"left_through", "LT"};
  if (s && r) return {"through_right", "TR"};
  if (l && r) return {"left_right", "LR"};  // a T's side street
  if (l) return {"left", "L"};
  if (r) return {"right", "R"};
  return {"through", "T"};
}

// A libsumo simulation of the net alone, closed when it goes.
class NetOnly {
 public:
  explicit NetOnly(const std::string& net_path) {
    if (!std::filesystem::exists(net_path))
      throw InputError(net_path, 0, "", "", "cannot open file");
    setenv("SUMO_HOME", "/usr/share/sumo", 0);
    libsumo::Simulation::start({"sumo", "-n", net_path, "--no-step-log", "true",
                                "--no-warnings", "true", "--begin", "0",
                                "--end", "1", "--duration-log.disable",
                                "true"});
  }
  ~NetOnly() { libsumo::Simulation::close(); }
  NetOnly(const NetOnly&) = delete;
  NetOnly& operator=(const NetOnly&) = delete;
};

}  // namespace

NetIntersection DescribeTrafficLight(const NetIntersectionOptions& o) {
  o.Validate();
  const NetOnly net(o.net_path);
  return DescribeRunningTrafficLight(o);
}

std::vector<NetTrafficLight> DescribeEveryTrafficLight(
    const NetIntersectionOptions& options) {
  NetIntersectionOptions o = options;
  o.tls_id = "all";
  o.Validate();
  const NetOnly net(o.net_path);
  std::vector<NetTrafficLight> out;
  for (const std::string& id : libsumo::TrafficLight::getIDList()) {
    NetTrafficLight t;
    t.tls_id = id;
    o.tls_id = id;
    try {
      t.result = DescribeRunningTrafficLight(o);
      t.described = true;
    } catch (const InputError& e) {
      t.error = e.what();
    } catch (const std::exception& e) {  // libsumo's own
      t.error = std::string("libsumo: ") + e.what();
    }
    out.push_back(std::move(t));
  }
  return out;
}

NetIntersection DescribeRunningTrafficLight(const NetIntersectionOptions& o) {
  const auto ids = libsumo::TrafficLight::getIDList();
  if (std::find(ids.begin(), ids.end(), o.tls_id) == ids.end()) {
    std::string list;
    for (const std::string& id : ids) list += (list.empty() ? "" : ", ") + id;
    throw InputError(o.net_path, 0, "--tls", o.tls_id,
                     "no such traffic light; the net has: " + list);
  }
  const std::string program = o.program_id.empty()
                                  ? libsumo::TrafficLight::getProgram(o.tls_id)
                                  : o.program_id;
  std::vector<std::string> states;
  std::vector<double> durations;
  for (const libsumo::TraCILogic& logic :
       libsumo::TrafficLight::getAllProgramLogics(o.tls_id))
    if (logic.programID == program)
      for (const auto& phase : logic.phases) {
        states.push_back(phase->state);
        durations.push_back(phase->duration);
      }
  if (states.empty()) {
    std::string have;
    for (const libsumo::TraCILogic& logic :
         libsumo::TrafficLight::getAllProgramLogics(o.tls_id))
      have += (have.empty() ? "" : ", ") + logic.programID + " (" +
              std::to_string(logic.phases.size()) + " phases)";
    throw InputError(o.net_path, 0, "--program", program,
                     "traffic light " + o.tls_id +
                         " has no such program with phases; it has: " +
                         (have.empty() ? "none" : have));
  }

  NetIntersection out;
  NetIntersectionSummary& sum = out.summary;
  Intersection& x = out.intersection;
  x.name = o.tls_id;
  for (double d : durations) sum.cycle_s += d;

  // Incoming lanes in link order, each with its link indices.
  const auto links = libsumo::TrafficLight::getControlledLinks(o.tls_id);
  std::vector<std::string> lanes;
  std::map<std::string, std::vector<int>> link_of;
  for (int k = 0; k < static_cast<int>(links.size()); ++k)
    for (const libsumo::TraCILink& link : links[k]) {
      if (!link_of.count(link.fromLane)) lanes.push_back(link.fromLane);
      link_of[link.fromLane].push_back(k);
    }
  // Lanes into the junction that the light does not control (a free right
  // turn): their connections run through the junction's internal lanes.
  {
    std::vector<std::string> prefixes;
    for (const std::string& j :
         libsumo::TrafficLight::getControlledJunctions(o.tls_id))
      prefixes.push_back(":" + j + "_");
    for (const std::string& lane : libsumo::Lane::getIDList()) {
      if (lane.empty() || lane[0] == ':' || link_of.count(lane)) continue;
      for (const libsumo::TraCIConnection& c : libsumo::Lane::getLinks(lane))
        if (std::any_of(prefixes.begin(), prefixes.end(),
                        [&](const std::string& p) {
                          return c.approachedInternal.rfind(p, 0) == 0;
                        })) {
          lanes.push_back(lane);
          link_of[lane];  // no controlled link: never red
          break;
        }
    }
  }
  sum.incoming_lanes = static_cast<int>(lanes.size());

  // A green phase (the estimator's phase) starts where a link turns green;
  // it runs to the next such start. A link green already (g -> G, a
  // permissive left going protected) starts nothing.
  const int n = static_cast<int>(states.size());
  auto green = [&](int p, int k) {
    return IsGreenSignal(states[(p + n) % n][k]);
  };
  std::vector<int> green_phases;  // program phase where each one starts
  for (int p = 0; p < n; ++p)
    for (size_t k = 0; k < states[p].size(); ++k)
      if (green(p, k) && !green(p - 1, k)) {
        green_phases.push_back(p);
        break;
      }
  if (green_phases.empty())
    throw InputError(o.net_path, 0, "--tls", o.tls_id,
                     "program " + program + " has no green phase");
  const int G = static_cast<int>(green_phases.size());
  auto group_of = [&](int p) {  // the green phase program phase p is in
    int g = G - 1;
    for (int i = 0; i < G; ++i)
      if (green_phases[i] <= p) g = i;
    return g;
  };
  // Clearance of each green phase: its program phases without a green link,
  // yellow while any link shows yellow, all-red after.
  std::vector<double> yellow(G, 0.0), all_red(G, 0.0);
  for (int p = 0; p < n; ++p) {
    const std::string& st = states[p];
    if (std::any_of(st.begin(), st.end(), IsGreenSignal)) continue;
    (std::any_of(st.begin(), st.end(), IsYellowSignal)
         ? yellow
         : all_red)[group_of(p)] += durations[p];
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double d : v) s += d;
    return v.empty() ? 0.0 : s / v.size();
  };
  // The defaults; each phase gets its own below.
  x.limits.yellow_s = mean(yellow);
  x.limits.all_red_s = mean(all_red);
  double shortest_green = INFINITY;
  for (int p : green_phases)
    shortest_green = std::min(shortest_green, durations[p]);
  x.limits.min_green_s = std::min(x.limits.min_green_s, shortest_green);
  x.limits.min_cycle_s = std::min(x.limits.min_cycle_s, sum.cycle_s);
  x.limits.max_cycle_s = std::max(x.limits.max_cycle_s, sum.cycle_s);

  // Lanes: approach, movement, the green phases they are green in.
  std::map<std::string, std::string> side_of_edge;
  std::map<std::string, int> sides;
  struct Described {
    std::string sumo, approach, movement, code;
    std::vector<int> greens;  // green phases (positions in green_phases)
    bool signalized;
  };
  auto lane_green = [&](const std::string& lane, int p) {
    for (int k : link_of[lane])
      if (green(p, k)) return true;
    return false;
  };
  std::vector<Described> described;
  for (const std::string& lane : lanes) {
    const std::string edge = libsumo::Lane::getEdgeID(lane);
    if (!side_of_edge.count(edge)) {
      std::string side = ApproachSide(lane);
      const int k = ++sides[side];
      side_of_edge[edge] = k == 1 ? side : side + std::to_string(k);
    }
    Described d{lane, side_of_edge[edge], "", "", {}, true};
    std::tie(d.movement, d.code) = Movement(lane);
    bool ever_red = false;
    for (int p = 0; p < n; ++p) {
      bool red = !link_of[lane].empty();  // an uncontrolled lane never is
      for (int k : link_of[lane]) red &= IsRedSignal(states[p][k]);
      ever_red |= red;
    }
    // A lane belongs to every green phase it is green at the start of (an
    // overlap belongs to two; the lane-cycles merge greens without a
    // clearance between them).
    for (int g = 0; g < G; ++g)
      if (lane_green(lane, green_phases[g])) d.greens.push_back(g);
    d.signalized = ever_red;
    if (!d.signalized) {
      described.push_back(d);
      continue;
    }
    if (d.greens.empty()) {
      sum.problems.push_back("lane " + lane + " is never green: left out");
      continue;
    }
    described.push_back(d);
  }
  if (described.empty())
    throw InputError(o.net_path, 0, "--tls", o.tls_id,
                     "no incoming lane of this traffic light can be described");
  if (std::none_of(described.begin(), described.end(),
                   [](const Described& d) { return d.signalized; }))
    throw InputError(o.net_path, 0, "--tls", o.tls_id,
                     "no incoming lane ever has a red in program " + program +
                         ": the light stops no one, so there is no queue to "
                         "estimate");

  // Phases whose lanes were all left out are dropped from the order.
  std::vector<int> kept_phase(G, -1);
  {
    std::vector<bool> used(G, false);
    for (const Described& d : described)
      if (d.signalized)
        for (int g : d.greens) used[g] = true;
    std::vector<int> starts;
    for (int g = 0; g < G; ++g) {
      if (used[g]) {
        kept_phase[g] = static_cast<int>(starts.size());
        starts.push_back(green_phases[g]);
      } else {
        sum.problems.push_back("the green phase starting at program phase " +
                               std::to_string(green_phases[g]) +
                               " serves only lanes left out: not in the "
                               "phase order");
      }
    }
    // Lanes whose green ends in a phase (not green at the next phase's
    // start) but at different times (a lagging left): the format gives a
    // phase one green.
    for (int g = 0; g < G; ++g) {
      if (kept_phase[g] < 0) continue;
      double lo = INFINITY, hi = 0;
      for (const Described& d : described) {
        if (!d.signalized ||
            std::find(d.greens.begin(), d.greens.end(), g) == d.greens.end() ||
            lane_green(d.sumo, green_phases[(g + 1) % G]))
          continue;
        double t = 0;
        for (int q = green_phases[g]; lane_green(d.sumo, q) && t < sum.cycle_s;
             ++q)
          t += durations[q % n];
        lo = std::min(lo, t), hi = std::max(hi, t);
      }
      if (hi - lo > 0.5) {
        std::ostringstream p;
        p << "the lanes of the green phase starting at program phase "
          << green_phases[g] << " end their green at different times (" << lo
          << "-" << hi << " s): the format gives a phase one green";
        sum.problems.push_back(p.str());
      }
    }
  }

  // Lane ids: approach_code, numbered when an approach has several.
  std::map<std::string, int> count, seen;
  for (const Described& d : described) ++count[d.approach + "_" + d.code];
  int phases = 0;
  for (int k : kept_phase) phases += k >= 0;
  x.phases.resize(phases);
  for (int p = 0; p < phases; ++p) x.phases[p].id = "P" + std::to_string(p + 1);
  // The kept phase each green phase's time goes to: its own, or the kept
  // phase before it (the cycle's last for dropped phases before the first).
  // It gets their clearance, and the recorder their seconds.
  std::vector<int> owner(G, -1);
  {
    int last = -1;
    for (int g = 0; g < G; ++g)
      if (kept_phase[g] >= 0) last = kept_phase[g];
    for (int g = 0; g < G; ++g)
      owner[g] =
          kept_phase[g] >= 0 ? kept_phase[g] : (g > 0 ? owner[g - 1] : last);
  }
  for (Phase& ph : x.phases) ph.yellow_s = ph.all_red_s = 0.0;
  for (int g = 0; g < G; ++g) {
    x.phases[owner[g]].yellow_s += yellow[g];
    x.phases[owner[g]].all_red_s += all_red[g];
  }
  for (const Described& d : described) {
    const std::string base = d.approach + "_" + d.code;
    Lane lane;
    lane.id = count[base] > 1 ? base + std::to_string(++seen[base]) : base;
    lane.approach = d.approach;
    lane.movement = d.movement;
    lane.signalized = d.signalized;
    const double length = libsumo::Lane::getLength(d.sumo);
    lane.storage_m = length;
    lane.detection_range_m = std::min(o.detection_range_m, length);
    if (length < o.detection_range_m) {
      std::ostringstream p;
      p << "lane " << d.sumo << " (" << lane.id << ") is " << length
        << " m long: its detection range is capped there";
      sum.problems.push_back(p.str());
    }
    lane.fd.free_speed_m_s = libsumo::Lane::getMaxSpeed(d.sumo);
    lane.fd.jam_spacing_m = o.jam_spacing_m;
    lane.fd.starting_wave_time_s =
        lane.detection_range_m / o.starting_wave_speed_m_s;
    const int index = static_cast<int>(x.lanes.size());
    if (d.signalized) {
      for (int g : d.greens) x.phases[kept_phase[g]].lanes.push_back(index);
      ++sum.signalized;
    }
    x.lanes.push_back(lane);
    out.layout.lanes.push_back({lane.id, d.sumo});
  }
  out.layout.tls_id = o.tls_id;
  out.program_id = program;
  // Each program phase to the kept phase it belongs to; a dropped phase's
  // time goes to the kept phase before it.
  out.program_phase.assign(n, -1);
  for (int p = 0; p < n; ++p) out.program_phase[p] = owner[group_of(p)];
  sum.described = static_cast<int>(x.lanes.size());
  sum.green_phases = phases;
  PhaseOrder order;
  order.id = "program_" + program;
  for (size_t p = 0; p < x.phases.size(); ++p)
    order.phases.push_back(static_cast<int>(p));
  x.phase_orders.push_back(order);
  // What the estimator will read: through its own checks.
  try {
    out.intersection = ParseIntersection(IntersectionToJson(x), o.net_path);
  } catch (const InputError& e) {
    throw InputError(o.net_path, 0, "--tls", o.tls_id,
                     std::string("the description fails the format's "
                                 "checks: ") +
                         e.what());
  }
  return out;
}

}  // namespace d2tsc
