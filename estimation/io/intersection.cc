#include "estimation/io/intersection.h"

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& pointer, const json& value,
                         const std::string& message) const {
    throw InputError(source_, 0, pointer, value.is_null() ? "" : value.dump(),
                     message);
  }

  const json& Get(const json& obj, const std::string& pointer,
                  const std::string& key) const {
    if (!obj.is_object()) Fail(pointer, obj, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) Fail(pointer + "/" + key, json(), "missing field");
    return *it;
  }

  std::string String(const json& v, const std::string& pointer) const {
    if (!v.is_string() || v.get<std::string>().empty())
      Fail(pointer, v, "expected a non-empty string");
    return v.get<std::string>();
  }

  double Positive(const json& v, const std::string& pointer) const {
    if (!v.is_number() || !(v.get<double>() > 0.0))
      Fail(pointer, v, "expected a positive number");
    return v.get<double>();
  }

  double NonNegative(const json& v, const std::string& pointer) const {
    if (!v.is_number() || !(v.get<double>() >= 0.0))
      Fail(pointer, v, "expected a non-negative number");
    return v.get<double>();
  }

  // Optional positive number with a default.
  double PositiveOr(const json& obj, const std::string& pointer,
                    const std::string& key, double fallback) const {
    auto it = obj.find(key);
    return it == obj.end() ? fallback : Positive(*it, pointer + "/" + key);
  }
  double NonNegativeOr(const json& obj, const std::string& pointer,
                       const std::string& key, double fallback) const {
    auto it = obj.find(key);
    return it == obj.end() ? fallback : NonNegative(*it, pointer + "/" + key);
  }

 private:
  std::string source_;
};

}  // namespace

std::optional<int> Intersection::LaneIndex(const std::string& id) const {
  for (size_t i = 0; i < lanes.size(); ++i)
    if (lanes[i].id == id) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Intersection::PhaseOrderIndex(const std::string& id) const {
  for (size_t i = 0; i < phase_orders.size(); ++i)
    if (phase_orders[i].id == id) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Intersection::GreenPosition(int order, int lane) const {
  const PhaseOrder& o = phase_orders.at(order);
  for (size_t p = 0; p < o.phases.size(); ++p)
    for (int l : phases[o.phases[p]].lanes)
      if (l == lane) return static_cast<int>(p);
  return std::nullopt;
}

std::vector<int> Intersection::GreenPositions(int order, int lane) const {
  const PhaseOrder& o = phase_orders.at(order);
  std::vector<int> out;
  for (size_t p = 0; p < o.phases.size(); ++p)
    for (int l : phases[o.phases[p]].lanes)
      if (l == lane) {
        out.push_back(static_cast<int>(p));
        break;
      }
  return out;
}

double Intersection::lost_time_s(int order) const {
  double lost = 0.0;
  for (int ph : phase_orders.at(order).phases)
    lost += phases[ph].clearance_s(limits);
  return lost;
}

bool Intersection::uniform_clearance() const {
  for (const Phase& ph : phases)
    if ((!std::isnan(ph.yellow_s) && ph.yellow_s != limits.yellow_s) ||
        (!std::isnan(ph.all_red_s) && ph.all_red_s != limits.all_red_s))
      return false;
  return true;
}

int Intersection::phases_per_cycle() const {
  return phase_orders.empty() ? 0
                              : static_cast<int>(phase_orders[0].phases.size());
}

Intersection ParseIntersection(const std::string& json_text,
                               const std::string& source) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    // Turn the byte offset into a line and column.
    int line = 1, column = 1;
    for (size_t i = 0; i + 1 < e.byte && i < json_text.size(); ++i) {
      if (json_text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw InputError(source, line, std::to_string(column), "",
                     std::string("malformed JSON: ") + e.what());
  } catch (const json::exception& e) {
    // A number too large for a double, say: no position to give.
    throw InputError(source, 0, "", "",
                     std::string("malformed JSON: ") + e.what());
  }
  try {
    Reader r(source);
    Intersection out;
    if (!doc.is_object()) r.Fail("", doc, "top level must be an object");
    out.name = doc.value("name", std::string("intersection"));
    out.count_interval_s =
        r.PositiveOr(doc, "", "count_interval_s", out.count_interval_s);
    out.flow_interval_s =
        r.PositiveOr(doc, "", "flow_interval_s", out.flow_interval_s);

    const json& lanes = r.Get(doc, "", "lanes");
    if (!lanes.is_array() || lanes.empty())
      r.Fail("/lanes", lanes, "expected a non-empty array");
    std::set<std::string> lane_ids;
    for (size_t i = 0; i < lanes.size(); ++i) {
      const std::string p = "/lanes/" + std::to_string(i);
      const json& jl = lanes[i];
      Lane lane;
      lane.id = r.String(r.Get(jl, p, "id"), p + "/id");
      if (!lane_ids.insert(lane.id).second)
        r.Fail(p + "/id", jl["id"], "duplicate lane id");
      if (lane.id.find_first_of(", \t\"") != std::string::npos)
        r.Fail(p + "/id", jl["id"],
               "lane id must not contain commas, blanks or quotes");
      lane.approach = jl.value("approach", std::string());
      lane.movement = jl.value("movement", std::string());
      if (jl.contains("signalized")) {
        if (!jl["signalized"].is_boolean())
          r.Fail(p + "/signalized", jl["signalized"], "expected true or false");
        lane.signalized = jl["signalized"].get<bool>();
      }
      lane.detection_range_m =
          r.PositiveOr(jl, p, "detection_range_m", lane.detection_range_m);
      lane.storage_m = r.PositiveOr(jl, p, "storage_m", lane.storage_m);
      if (lane.storage_m < lane.detection_range_m)
        r.Fail(p + "/storage_m", jl["storage_m"],
               "shorter than the lane's detection range");
      if (jl.contains("fd")) {
        const json& fd = jl["fd"];
        const std::string fp = p + "/fd";
        if (!fd.is_object()) r.Fail(fp, fd, "expected an object");
        lane.fd.jam_spacing_m =
            r.PositiveOr(fd, fp, "jam_spacing_m", lane.fd.jam_spacing_m);
        lane.fd.starting_wave_time_s = r.PositiveOr(
            fd, fp, "starting_wave_time_s", lane.fd.starting_wave_time_s);
        lane.fd.free_speed_m_s =
            r.PositiveOr(fd, fp, "free_speed_m_s", lane.fd.free_speed_m_s);
      }
      out.lanes.push_back(lane);
    }

    const json& phases = r.Get(doc, "", "phases");
    if (!phases.is_array() || phases.empty())
      r.Fail("/phases", phases, "expected a non-empty array");
    std::map<std::string, int> phase_index;
    for (size_t i = 0; i < phases.size(); ++i) {
      const std::string p = "/phases/" + std::to_string(i);
      Phase phase;
      phase.id = r.String(r.Get(phases[i], p, "id"), p + "/id");
      if (!phase_index.emplace(phase.id, static_cast<int>(i)).second)
        r.Fail(p + "/id", phases[i]["id"], "duplicate phase id");
      const json& gl = r.Get(phases[i], p, "lanes");
      if (!gl.is_array() || gl.empty())
        r.Fail(p + "/lanes", gl, "expected a non-empty array of lane ids");
      for (size_t j = 0; j < gl.size(); ++j) {
        const std::string lp = p + "/lanes/" + std::to_string(j);
        auto li = out.LaneIndex(r.String(gl[j], lp));
        if (!li) r.Fail(lp, gl[j], "unknown lane id");
        if (!out.lanes[*li].signalized)
          r.Fail(lp, gl[j], "lane is declared unsignalized");
        phase.lanes.push_back(*li);
      }
      // NaN until the timing limits give the default.
      phase.yellow_s = r.NonNegativeOr(phases[i], p, "yellow_s", NAN);
      phase.all_red_s = r.NonNegativeOr(phases[i], p, "all_red_s", NAN);
      out.phases.push_back(phase);
    }

    const json& orders = r.Get(doc, "", "phase_orders");
    if (!orders.is_array() || orders.empty())
      r.Fail("/phase_orders", orders, "expected a non-empty array");
    for (size_t i = 0; i < orders.size(); ++i) {
      const std::string p = "/phase_orders/" + std::to_string(i);
      PhaseOrder order;
      const json& id = r.Get(orders[i], p, "id");
      order.id = id.is_number_integer() ? std::to_string(id.get<long>())
                                        : r.String(id, p + "/id");
      if (out.PhaseOrderIndex(order.id))
        r.Fail(p + "/id", id, "duplicate phase order id");
      const json& seq = r.Get(orders[i], p, "phases");
      if (!seq.is_array() || seq.empty())
        r.Fail(p + "/phases", seq, "expected a non-empty array of phase ids");
      for (size_t j = 0; j < seq.size(); ++j) {
        const std::string sp = p + "/phases/" + std::to_string(j);
        auto it = phase_index.find(r.String(seq[j], sp));
        if (it == phase_index.end()) r.Fail(sp, seq[j], "unknown phase id");
        order.phases.push_back(it->second);
      }
      if (!out.phase_orders.empty() &&
          order.phases.size() != out.phase_orders[0].phases.size())
        r.Fail(p + "/phases", seq,
               "every phase order must have the same number of phases");
      out.phase_orders.push_back(order);
      // Each signalized lane is green in some phase of the order.
      const int k = static_cast<int>(out.phase_orders.size()) - 1;
      for (size_t l = 0; l < out.lanes.size(); ++l) {
        if (!out.lanes[l].signalized) continue;
        const size_t greens = out.GreenPositions(k, static_cast<int>(l)).size();
        if (greens == 0)
          r.Fail(p + "/phases", seq,
                 "signalized lane '" + out.lanes[l].id +
                     "' is green in no phase of this order");
      }
    }

    if (doc.contains("timing_limits")) {
      const json& tl = doc["timing_limits"];
      const std::string p = "/timing_limits";
      TimingLimits& L = out.limits;
      L.min_green_s = r.PositiveOr(tl, p, "min_green_s", L.min_green_s);
      L.min_cycle_s = r.PositiveOr(tl, p, "min_cycle_s", L.min_cycle_s);
      L.max_cycle_s = r.PositiveOr(tl, p, "max_cycle_s", L.max_cycle_s);
      L.yellow_s = r.NonNegativeOr(tl, p, "yellow_s", L.yellow_s);
      L.all_red_s = r.NonNegativeOr(tl, p, "all_red_s", L.all_red_s);
      if (L.max_cycle_s < L.min_cycle_s)
        r.Fail(p + "/max_cycle_s", tl["max_cycle_s"],
               "must not be below min_cycle_s");
    }
    for (Phase& ph : out.phases) {
      if (std::isnan(ph.yellow_s)) ph.yellow_s = out.limits.yellow_s;
      if (std::isnan(ph.all_red_s)) ph.all_red_s = out.limits.all_red_s;
    }
    // A lane green in every phase is red only in the clearances: without
    // any, it is never stopped.
    for (size_t k = 0; k < out.phase_orders.size(); ++k)
      for (size_t l = 0; l < out.lanes.size(); ++l)
        if (out.lanes[l].signalized &&
            out.GreenPositions(k, l).size() ==
                out.phase_orders[k].phases.size() &&
            out.lost_time_s(k) == 0.0)
          r.Fail("/phase_orders/" + std::to_string(k) + "/phases",
                 doc["phase_orders"][k]["phases"],
                 "signalized lane '" + out.lanes[l].id +
                     "' is green in every phase of this order, which has "
                     "no clearance, so it is never red: mark it "
                     "\"signalized\": false");
    return out;
  } catch (const json::exception& e) {
    // A field of the wrong JSON type that the checks above did not name.
    throw InputError(source, 0, "", "",
                     std::string("unexpected JSON value: ") + e.what());
  }
}

Intersection ReadIntersection(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseIntersection(ss.str(), path);
}

std::string IntersectionToJson(const Intersection& x) {
  json doc;
  doc["name"] = x.name;
  doc["count_interval_s"] = x.count_interval_s;
  doc["flow_interval_s"] = x.flow_interval_s;
  doc["lanes"] = json::array();
  for (const Lane& l : x.lanes) {
    json lane = {{"id", l.id},
                 {"approach", l.approach},
                 {"movement", l.movement},
                 {"signalized", l.signalized},
                 {"detection_range_m", l.detection_range_m},
                 {"fd",
                  {{"jam_spacing_m", l.fd.jam_spacing_m},
                   {"starting_wave_time_s", l.fd.starting_wave_time_s},
                   {"free_speed_m_s", l.fd.free_speed_m_s}}}};
    if (std::isfinite(l.storage_m)) lane["storage_m"] = l.storage_m;
    doc["lanes"].push_back(lane);
  }
  doc["phases"] = json::array();
  for (const Phase& p : x.phases) {
    json lanes = json::array();
    for (int l : p.lanes) lanes.push_back(x.lanes[l].id);
    json phase = {{"id", p.id}, {"lanes", lanes}};
    // Only a clearance of its own: the limits' default stays the default.
    if (!std::isnan(p.yellow_s) && p.yellow_s != x.limits.yellow_s)
      phase["yellow_s"] = p.yellow_s;
    if (!std::isnan(p.all_red_s) && p.all_red_s != x.limits.all_red_s)
      phase["all_red_s"] = p.all_red_s;
    doc["phases"].push_back(phase);
  }
  doc["phase_orders"] = json::array();
  for (const PhaseOrder& o : x.phase_orders) {
    json seq = json::array();
    for (int p : o.phases) seq.push_back(x.phases[p].id);
    doc["phase_orders"].push_back({{"id", o.id}, {"phases", seq}});
  }
  doc["timing_limits"] = {{"min_green_s", x.limits.min_green_s},
                          {"min_cycle_s", x.limits.min_cycle_s},
                          {"max_cycle_s", x.limits.max_cycle_s},
                          {"yellow_s", x.limits.yellow_s},
                          {"all_red_s", x.limits.all_red_s}};
  return doc.dump(2) + "\n";
}

}  // namespace d2tsc
