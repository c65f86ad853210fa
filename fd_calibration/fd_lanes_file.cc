#include "fd_calibration/fd_lanes_file.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {

using nlohmann::json;

void WriteFdLanesJson(const std::string& path, const std::string& provenance,
                      const FdCalibrationResult& result) {
  json lanes = json::array();
  for (const LaneFdCalibration& r : result.lanes) {
    // A lane with nothing identified, or worse on held-out days, keeps
    // intersection.json's FD: infer --fd changes only lanes listed.
    if (!FdAnyCalibrated(r) || FdWorseOnHoldout(r)) continue;
    json calibrated = json::array();
    if (r.jam_spacing_m.calibrated) calibrated.push_back("jam_spacing_m");
    if (r.starting_wave_time_s.calibrated)
      calibrated.push_back("starting_wave_time_s");
    if (r.free_speed_m_s.calibrated) calibrated.push_back("free_speed_m_s");
    lanes.push_back({{"id", r.lane},
                     {"jam_spacing_m", r.fd.jam_spacing_m},
                     {"starting_wave_time_s", r.fd.starting_wave_time_s},
                     {"free_speed_m_s", r.fd.free_speed_m_s},
                     {"calibrated", calibrated}});
  }
  const json doc = {{"provenance", provenance}, {"lanes", lanes}};
  OutputFile out(path);
  out << doc.dump(2) << "\n";
  out.Commit();
}

int ApplyFdLanesJson(const std::string& path, Intersection* x) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "", "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw InputError(path, 0, "", "", std::string("not JSON: ") + e.what());
  }
  auto fail = [&](const std::string& pointer, const json& v,
                  const std::string& why) {
    throw InputError(path, 0, pointer, v.is_null() ? "" : v.dump(), why);
  };
  if (!doc.is_object() || !doc.contains("lanes") || !doc["lanes"].is_array())
    fail("/lanes", json(), "missing array");
  std::set<std::string> seen;
  int applied = 0;
  for (size_t i = 0; i < doc["lanes"].size(); ++i) {
    const json& e = doc["lanes"][i];
    const std::string at = "/lanes/" + std::to_string(i);
    if (!e.is_object() || !e.contains("id") || !e["id"].is_string())
      fail(at + "/id", e.is_object() && e.contains("id") ? e["id"] : json(),
           "missing lane id");
    const std::string id = e["id"];
    const std::optional<int> lane = x->LaneIndex(id);
    if (!lane) fail(at + "/id", e["id"], "no such lane in the intersection");
    if (!seen.insert(id).second) fail(at + "/id", e["id"], "duplicate lane");
    FundamentalDiagram& fd = x->lanes[*lane].fd;
    auto positive = [&](const char* key, double* out) {
      if (!e.contains(key)) fail(at + "/" + key, json(), "missing field");
      const json& v = e[key];
      if (!v.is_number() || !(v.get<double>() > 0))
        fail(at + "/" + key, v, "must be a positive number");
      *out = v.get<double>();
    };
    positive("jam_spacing_m", &fd.jam_spacing_m);
    positive("starting_wave_time_s", &fd.starting_wave_time_s);
    positive("free_speed_m_s", &fd.free_speed_m_s);
    ++applied;
  }
  return applied;
}

}  // namespace d2tsc
