#include "estimation/uncertainty/interval_calibration.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>
#include <utility>

#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {
namespace {

// Standard normal quantiles at kPredictiveLevels.
constexpr std::array<double, 9> kGaussianZ = {-1.959964, -1.644854, -1.281552,
                                              -0.674490, 0.0,       0.674490,
                                              1.281552,  1.644854,  1.959964};

double LogLikelihood(const std::vector<CalibrationRow>& rows, double floor,
                     double slope) {
  double ll = 0.0;
  const double f2 = floor * floor, b2 = slope * slope;
  for (const CalibrationRow& r : rows) {
    const double v = r.sd * r.sd + f2 + b2 * r.point * r.point;
    if (!(v > 0)) return -std::numeric_limits<double>::infinity();
    const double e = r.truth - r.point;
    ll -= 0.5 * (std::log(v) + e * e / v);
  }
  return ll;
}

}  // namespace

const char* PredictiveLevelName(size_t i) {
  static const char* const kNames[] = {"p025", "p05", "p10", "p25", "p50",
                                       "p75",  "p90", "p95", "p975"};
  static_assert(std::size(kNames) == kPredictiveLevels.size());
  return kNames[i];
}

double PredictiveQuantiles::at(double level) const {
  for (size_t i = 0; i < kPredictiveLevels.size(); ++i)
    if (std::abs(kPredictiveLevels[i] - level) < 1e-9) return q[i];
  return std::numeric_limits<double>::quiet_NaN();
}

void IntervalCalibrationOptions::Validate() const {
  if (min_rows < 10) throw OptionError("min_rows", "must be at least 10");
  if (min_days_left_out < 0 || min_days_left_out == 1)
    throw OptionError("min_days_left_out",
                      "must be 0 (in sample) or at least 2");
}

IntervalCalibration IntervalCalibration::DefaultFor(bool newell_model,
                                                    bool sampled) {
  if (!newell_model) return None();
  return sampled ? Default() : DefaultCeres();
}

PredictiveQuantiles IntervalCalibration::Predict(const std::string& quantity,
                                                 const std::string& class_name,
                                                 double point, double sd,
                                                 double lower) const {
  PredictiveQuantiles p;
  if (!std::isfinite(point)) return p;
  if (!std::isfinite(sd)) sd = 0.0;  // a point estimate: model error only
  const DiscrepancyClass* c = Find(quantity, class_name);
  if (c == nullptr) return p;
  const double s = std::sqrt(sd * sd + c->floor * c->floor +
                             c->slope * c->slope * point * point);
  for (size_t i = 0; i < p.q.size(); ++i)
    p.q[i] = std::max(lower, point + s * c->z[i]);
  p.valid = true;
  return p;
}

const DiscrepancyClass* IntervalCalibration::Find(
    const std::string& quantity, const std::string& class_name) const {
  for (const DiscrepancyClass& c : classes_)
    if (c.quantity == quantity && c.name == class_name) return &c;
  return nullptr;
}

bool IntervalCalibration::HasClass(const std::string& quantity,
                                   const std::string& class_name) const {
  return Find(quantity, class_name) != nullptr;
}

namespace {

// Floor and slope of s by Gaussian maximum likelihood: a coarse grid in log
// space (with zero), then two finer passes around the best point.
std::pair<double, double> FitScale(const std::vector<CalibrationRow>& rows) {
  std::vector<double> abs_err;
  abs_err.reserve(rows.size());
  for (const CalibrationRow& r : rows)
    abs_err.push_back(std::abs(r.truth - r.point));
  std::sort(abs_err.begin(), abs_err.end());
  const double scale = std::max(SortedQuantile(abs_err, 0.5), 1e-6);
  double best_f = 0.0, best_b = 0.0;
  double best = LogLikelihood(rows, 0.0, 0.0);
  auto consider = [&](double f, double b) {
    const double ll = LogLikelihood(rows, f, b);
    if (ll > best) {
      best = ll;
      best_f = f;
      best_b = b;
    }
  };
  for (int i = -1; i < 20; ++i) {
    const double f = i < 0 ? 0.0 : scale * std::pow(10.0, -2.0 + 0.2 * i);
    for (int j = -1; j < 20; ++j) {
      const double b = j < 0 ? 0.0 : std::pow(10.0, -3.0 + 0.175 * j);
      consider(f, b);
    }
  }
  for (double step : {1.25, 1.06}) {
    const double f0 = best_f > 0 ? best_f : scale * 1e-2;
    const double b0 = best_b > 0 ? best_b : 1e-3;
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        consider(f0 * std::pow(step, i), b0 * std::pow(step, j));
  }
  return {best_f, best_b};
}

double Standardised(const CalibrationRow& r, double floor, double slope) {
  const double s = std::sqrt(r.sd * r.sd + floor * floor +
                             slope * slope * r.point * r.point);
  return s > 0 ? (r.truth - r.point) / s : 0.0;
}

}  // namespace

DiscrepancyClass FitDiscrepancyClass(const std::string& quantity,
                                     const std::string& name,
                                     const std::vector<CalibrationRow>& rows,
                                     const IntervalCalibrationOptions& o) {
  o.Validate();
  DiscrepancyClass c;
  c.quantity = quantity;
  c.name = name;
  c.n = static_cast<int>(rows.size());
  c.z = kGaussianZ;
  if (rows.empty()) return c;
  std::tie(c.floor, c.slope) = FitScale(rows);
  if (c.n < o.min_rows) return c;
  std::map<int, std::vector<CalibrationRow>> by_day;
  for (const CalibrationRow& r : rows) by_day[r.group].push_back(r);
  std::vector<double> z;
  z.reserve(rows.size());
  if (o.min_days_left_out > 0 &&
      static_cast<int>(by_day.size()) >= o.min_days_left_out) {
    for (const auto& [day, held_out] : by_day) {
      std::vector<CalibrationRow> rest;
      rest.reserve(rows.size() - held_out.size());
      for (const CalibrationRow& r : rows)
        if (r.group != day) rest.push_back(r);
      const auto [floor, slope] = FitScale(rest);
      for (const CalibrationRow& r : held_out)
        z.push_back(Standardised(r, floor, slope));
    }
  } else {
    for (const CalibrationRow& r : rows)
      z.push_back(Standardised(r, c.floor, c.slope));
  }
  std::sort(z.begin(), z.end());
  for (size_t i = 0; i < c.z.size(); ++i)
    c.z[i] = SortedQuantile(z, kPredictiveLevels[i]);
  return c;
}

IntervalCalibration IntervalCalibration::ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "", "cannot open file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, "", "", std::string("not JSON: ") + e.what());
  }
  IntervalCalibration cal;
  try {
    for (const auto& c : j.at("classes")) {
      DiscrepancyClass d;
      d.quantity = c.at("quantity").get<std::string>();
      d.name = c.at("class").get<std::string>();
      d.floor = c.at("floor").get<double>();
      d.slope = c.at("slope").get<double>();
      const auto z = c.at("z").get<std::vector<double>>();
      if (z.size() != d.z.size())
        throw InputError(path, 0, "/classes/z", std::to_string(z.size()),
                         "expected 9 quantiles");
      std::copy(z.begin(), z.end(), d.z.begin());
      d.n = c.value("n", 0);
      cal.Add(d);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, "", "", e.what());
  }
  return cal;
}

void IntervalCalibration::WriteJson(const std::string& path,
                                    const std::string& provenance) const {
  nlohmann::json j;
  j["provenance"] = provenance;
  j["levels"] = kPredictiveLevels;
  j["classes"] = nlohmann::json::array();
  for (const DiscrepancyClass& c : classes_)
    j["classes"].push_back({{"quantity", c.quantity},
                            {"class", c.name},
                            {"floor", c.floor},
                            {"slope", c.slope},
                            {"z", c.z},
                            {"n", c.n}});
  OutputFile out(path);
  out << j.dump(2) << "\n";
  out.Commit();
}

}  // namespace d2tsc
