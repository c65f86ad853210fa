#include "estimation/inference/fit_input_dump.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "estimation/io/output_file.h"

namespace d2tsc {
namespace {

using nlohmann::json;

// JSON has no infinity or NaN: an absent mixture component (log weight
// -infinity) and an unknown count are written as null, which the reader
// maps back.
json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json GaussJson(const NewellCycleDensity::Gauss& g) {
  return json::array({Number(g.log_c), g.mean, g.inv_2var});
}

json PointJson(const Point3& x) { return json::array({x[0], x[1], x[2]}); }

json MatrixJson(const Eigen::MatrixXd& m, int rows, int cols) {
  json out = json::array();
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) out.push_back(m(i, j));
  return out;
}

}  // namespace

void FitInputDump::Add(const LaneCycle& cycle, const std::string& lane_id,
                       const GpFactor& factor, const NewellLane& lane,
                       const NewellCycle& geometry,
                       const NewellCycleDensity& target,
                       const NewellQuantities& quantities, const Box& box,
                       const LaplaceProposal* laplace, bool correct_to_counts) {
  json j;
  j["lane"] = cycle.lane;
  j["lane_id"] = lane_id;
  j["start_s"] = cycle.start_s;
  j["t"] = cycle.t_s;
  j["y"] = cycle.count_veh;
  j["geometry"] = {lane.range_m,           lane.jam_density_veh_m,
                   lane.free_speed_m_s,    lane.starting_wave_s,
                   Number(lane.storage_m), lane.halt_time_s};
  j["cycle"] = {geometry.red_s, geometry.green_s, geometry.prev_green_s,
                Number(geometry.prev_departures_veh)};
  j["flow"] = {target.flow_veh(), target.flow_sd_veh()};
  const NewellCycleDensity::PriorTerms& p = target.prior_terms();
  j["prior"] = {{"log_arrival", GaussJson(p.log_arrival)},
                {"arrival_uniform", Number(p.arrival_uniform)},
                {"saturation", GaussJson(p.saturation)},
                {"spike", GaussJson(p.spike)},
                {"residual", GaussJson(p.residual)},
                {"residual_uniform", Number(p.residual_uniform)}};
  j["box"] = {PointJson(box.lower), PointJson(box.upper)};
  j["correct_to_counts"] = correct_to_counts;
  // Check points: the MAP, and two fixed places in the box.
  const Point3 width = box.upper - box.lower;
  std::vector<Point3> points = {
      box.lower + width.cwiseProduct(Point3(0.02, 0.3, 0.01)),
      box.lower + width.cwiseProduct(Point3(0.1, 0.5, 0.05))};
  if (laplace) {
    j["laplace"] = {{"mean", PointJson(laplace->mean)},
                    {"covariance", MatrixJson(laplace->covariance, 3, 3)}};
    points.push_back(laplace->mean.cwiseMax(box.lower).cwiseMin(box.upper));
  } else {
    j["laplace"] = nullptr;
  }
  json checks = json::array();
  for (const Point3& x : points) {
    const DrawQuantities q = quantities(x);
    checks.push_back({x[0], x[1], x[2], Number(target(x)), q.delay_veh_s,
                      q.max_queue_m, q.end_residual_veh, q.departures_veh});
  }
  j["checks"] = checks;
  std::string body = j.dump();
  body = body.substr(1, body.size() - 2);  // the members, for Write's id
  std::lock_guard<std::mutex> lock(mu_);
  records_[{cycle.lane, cycle.start_s}] = Record{&factor, std::move(body)};
}

int FitInputDump::Write(const std::string& path) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<const GpFactor*, int> ids;
  OutputFile out(path);
  for (const auto& [key, r] : records_) {
    if (ids.count(r.factor)) continue;
    const int id = static_cast<int>(ids.size());
    ids[r.factor] = id;
    const GpFactor& f = *r.factor;
    const int n = f.size();
    json j;
    j["factor"] = id;
    j["n"] = n;
    j["log_normaliser"] = f.log_normaliser();
    j["whitening"] = MatrixJson(f.whitening(), n, n);
    j["smoother"] = MatrixJson(f.smoother(), n, n);  // without the padding
    out << j.dump() << "\n";
  }
  for (const auto& [key, r] : records_)
    out << "{\"factor\":" << ids.at(r.factor) << "," << r.body << "}\n";
  out.Commit();
  return static_cast<int>(records_.size());
}

}  // namespace d2tsc
