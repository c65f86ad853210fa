#include "estimation/inference/newell_options.h"

#include "estimation/inference/r0_stretch.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

void NewellOptions::Validate() const {
  if (!(flow_sd_veh > 0)) throw OptionError("flow_sd_veh", "must be positive");
  if (!(flow_sd_share >= 0))
    throw OptionError("flow_sd_share", "must be non-negative");
  if (!(demand_log_sd > 0))
    throw OptionError("demand_log_sd", "must be positive");
  if (!(demand_window_s > 0))
    throw OptionError("demand_window_s", "must be positive");
  if (!(demand_saturated_share > 0 && demand_saturated_share <= 1))
    throw OptionError("demand_saturated_share", "must be in (0, 1]");
  if (!(arrival_uniform_weight > 0 && arrival_uniform_weight < 1))
    throw OptionError("arrival_uniform_weight", "must be in (0, 1)");
  if (!(saturation_sd_veh_s > 0))
    throw OptionError("saturation_sd_veh_s", "must be positive");
  if (!(saturation_mean_veh_s > 0))
    throw OptionError("saturation_mean_veh_s", "must be positive");
  if (!(residual_noise_veh > 0))
    throw OptionError("residual_noise_veh", "must be positive");
  if (!(residual_noise_share >= 0))
    throw OptionError("residual_noise_share", "must be non-negative");
  if (!(residual_zero_scale_veh > 0))
    throw OptionError("residual_zero_scale_veh", "must be positive");
  R0Stretch(r0_stretch_slope, r0_stretch_knee_veh);  // throws naming them
  if (!(shear_min_flow_sds >= 0))
    throw OptionError("shear_min_flow_sds", "must be non-negative");
  if (!(halt_time_s >= 0))
    throw OptionError("halt_time_s", "must be non-negative");
  if (!(default_storage_m > 0))
    throw OptionError("default_storage_m", "must be positive");
}

}  // namespace d2tsc
