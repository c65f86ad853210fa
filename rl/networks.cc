#include "rl/networks.h"

#include <dlfcn.h>

namespace d2tsc::rl {

torch::nn::Sequential Mlp(int in, int out, const NetworkConfig& n) {
  torch::nn::Sequential s;
  int d = in;
  for (int i = 0; i < n.layers; ++i) {
    s->push_back(torch::nn::Linear(d, n.hidden));
    s->push_back(torch::nn::ReLU());
    d = n.hidden;
  }
  s->push_back(torch::nn::Linear(d, out));
  return s;
}

void SoftUpdate(torch::nn::Sequential& target, const torch::nn::Sequential& src,
                double rate) {
  torch::NoGradGuard g;
  auto tp = target->parameters();
  auto sp = src->parameters();
  for (size_t i = 0; i < tp.size(); ++i) tp[i].mul_(1 - rate).add_(sp[i], rate);
}

void HardCopy(torch::nn::Sequential& target, const torch::nn::Sequential& src) {
  SoftUpdate(target, src, 1.0);
}

torch::Tensor FromFloats(const std::vector<float>& v, int64_t rows,
                         int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols},
                          torch::kFloat32)
      .clone();
}

// torch::set_num_threads does not reach the BLAS: OpenBLAS keeps its own
// pool, one thread per core, whose threads spin against each other and any
// second process (2.5x slower per step on two vCPUs). Looked up at run time
// because libblas.so.3 may be another BLAS (the Debian alternative), which
// has no such call.
void UseOneMathThread() {
  torch::set_num_threads(1);
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(
          dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(1);
}

torch::Tensor Normaliser::Apply(const std::vector<double>& s) const {
  std::vector<float> v(s.size());
  for (size_t j = 0; j < s.size(); ++j)
    v[j] = static_cast<float>((s[j] - mean[j]) / sd[j]);
  return FromFloats(v, 1, static_cast<int64_t>(v.size()));
}

}  // namespace d2tsc::rl
