// TD3+BC (Fujimoto and Gu 2021): twin critics with target policy smoothing,
// and a delayed deterministic actor (the policy mean in z-space) trained on
// lambda Q plus a squared distance to the dataset action.
#include "rl/learners/learners.h"
#include "rl/losses.h"
#include "rl/plan_distribution.h"

namespace d2tsc::rl {

TrainStepLosses Td3BcStep(LearnerState& m, const Batch& b) {
  const Td3BcConfig& c = m.cfg.td3bc;
  const NetworkConfig& n = m.cfg.net;
  torch::Tensor target;
  {
    torch::NoGradGuard g;
    const torch::Tensor mu2 = PolicyHead(m.policy_target, b.s2, n).first;
    const torch::Tensor noise =
        torch::clamp(m.Randn(b.s.size(0), m.Z) * c.policy_noise, -c.noise_clip,
                     c.noise_clip);
    const torch::Tensor a2 = ZToAction(mu2 + noise);
    target = b.r + n.discount * torch::min(m.Q(m.q1_target, b.s2, a2),
                                           m.Q(m.q2_target, b.s2, a2));
  }
  const torch::Tensor q_loss = torch::mse_loss(m.Q(m.q1, b.s, b.a), target) +
                               torch::mse_loss(m.Q(m.q2, b.s, b.a), target);
  LearnerState::Descend(*m.q_opt, q_loss);
  TrainStepLosses out{NAN, q_loss.item<double>(), NAN};
  if ((m.step + 1) % c.policy_delay == 0) {
    const torch::Tensor pa = ZToAction(PolicyHead(m.policy, b.s, n).first);
    const torch::Tensor p_loss =
        Td3BcActorLoss(m.Q(m.q1, b.s, pa), pa, b.a, c.alpha);
    LearnerState::Descend(*m.policy_opt, p_loss);
    out.policy = p_loss.item<double>();
    SoftUpdate(m.policy_target, m.policy, n.target_update);
    m.UpdateQTargets();
  }
  return out;
}

}  // namespace d2tsc::rl
