// The networks of the offline learners and the tensor plumbing they share:
// MLPs at the config's sizes, target-network updates, float tensors from the
// dataset's vectors, and the state normalisation of a checkpoint. Includes
// torch: only for rl/ translation units.
#ifndef D2TSC_RL_NETWORKS_H_
#define D2TSC_RL_NETWORKS_H_

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "rl/offline_learner_config.h"

namespace d2tsc::rl {

// layers x (Linear(hidden), ReLU), then Linear(out).
torch::nn::Sequential Mlp(int in, int out, const NetworkConfig& n);

// target <- (1 - rate) target + rate src, parameter by parameter.
void SoftUpdate(torch::nn::Sequential& target, const torch::nn::Sequential& src,
                double rate);
void HardCopy(torch::nn::Sequential& target, const torch::nn::Sequential& src);

// A rows x cols float tensor owning a copy of v.
torch::Tensor FromFloats(const std::vector<float>& v, int64_t rows,
                         int64_t cols);

// One thread for all of torch's math, the BLAS's included.
void UseOneMathThread();

// The dataset's state standardisation, kept in the checkpoint.
struct Normaliser {
  std::vector<float> mean, sd;
  // A 1 x S tensor of the standardised raw state s.
  torch::Tensor Apply(const std::vector<double>& s) const;
};

}  // namespace d2tsc::rl

#endif  // D2TSC_RL_NETWORKS_H_
