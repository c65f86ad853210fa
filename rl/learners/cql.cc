// Conservative Q-Learning, CQL(H) (Kumar et al. 2020) on a SAC learner with
// a fixed temperature: the critics' Bellman loss plus a penalty pushing Q
// down on actions sampled from the policy and uniformly over the plan set,
// and up on the dataset's. Options: the importance-sampled log-sum-exp, the
// Lagrangian weight, and a warm-up in which the policy clones the data.
#include <cmath>

#include "rl/learners/learners.h"
#include "rl/losses.h"
#include "rl/plan_distribution.h"

namespace d2tsc::rl {

namespace {

// A reparameterised draw from the policy at states st, with its log-density
// on plans and, if logp_z, on z.
torch::Tensor SamplePolicy(LearnerState& m, const torch::Tensor& st,
                           torch::Tensor* logp,
                           torch::Tensor* logp_z = nullptr) {
  auto [mu, log_std] = PolicyHead(m.policy, st, m.cfg.net);
  const torch::Tensor z = mu + log_std.exp() * m.Randn(st.size(0), m.Z);
  const torch::Tensor act = ZToAction(z);
  const torch::Tensor lz = GaussianLogPdf(z, mu, log_std);
  *logp = lz - LogDetJacobian(act);
  if (logp_z) *logp_z = lz;
  return act;
}

}  // namespace

TrainStepLosses CqlStep(LearnerState& m, const Batch& b) {
  const CqlConfig& c = m.cfg.cql;
  const double ent = c.entropy;
  const int n = c.sampled_actions;
  const int64_t B = b.s.size(0);
  torch::Tensor target;
  {
    torch::NoGradGuard g;
    torch::Tensor logp2;
    const torch::Tensor a2 = SamplePolicy(m, b.s2, &logp2);
    target =
        b.r + m.cfg.net.discount * (torch::min(m.Q(m.q1_target, b.s2, a2),
                                               m.Q(m.q2_target, b.s2, a2)) -
                                    ent * logp2);
  }
  // Penalty actions: n from the policy and n uniform, either over the
  // plan set (the cycle's fraction uniform, the splits Dirichlet(1),
  // density (P-1)! for P phases) or over the box [-b, b]^Z of the policy's
  // z (uniform_z_box b > 0), which puts most of its draws near the plan
  // set's corners, where an actor that climbs the critics ends up. With
  // importance sampling each exp Q is divided by its proposal's density
  // relative to the uniform's (in the uniform's space), so the
  // log-mean-exp estimates log of the uniform mean of exp Q, and a Q flat
  // over the plans has a gap of 0 whatever the number of phases.
  torch::Tensor s_rep = b.s.repeat_interleave(n, 0), a_pi, a_uni, offset;
  {
    torch::NoGradGuard g;
    torch::Tensor logp_pi, logp_pi_z;
    a_pi = SamplePolicy(m, s_rep, &logp_pi, &logp_pi_z);
    if (c.uniform_z_box > 0) {
      const float box = static_cast<float>(c.uniform_z_box);
      a_uni = ZToAction(m.Uniform(B * n, m.Z, -box, box));
    } else {
      const torch::Tensor cyc = m.Uniform(B * n, 1, 1e-3f, 1 - 1e-3f);
      const torch::Tensor e = -torch::log(m.Uniform(B * n, m.A - 1, 1e-6f, 1));
      a_uni = torch::cat({cyc, e / e.sum(1, true)}, 1);
    }
    // Only with importance sampling: otherwise no offset is built or
    // subtracted on each step.
    if (c.importance_sampling) {
      const bool in_z = c.uniform_z_box > 0;
      const double log_uniform =
          in_z ? -m.Z * std::log(2 * c.uniform_z_box)
               : std::lgamma(static_cast<double>(m.A - 1));
      offset = torch::cat({(in_z ? logp_pi_z : logp_pi).view({B, n}) -
                               static_cast<float>(log_uniform),
                           torch::zeros({B, n})},
                          1);
    }
  }
  const double log_count = std::log(2.0 * n);
  torch::Tensor bellman = torch::zeros({}), gap = torch::zeros({});
  for (torch::nn::Sequential* q : {&m.q1, &m.q2}) {
    const torch::Tensor qd = m.Q(*q, b.s, b.a);
    const torch::Tensor qs = torch::cat(
        {m.Q(*q, s_rep, a_pi).view({B, n}), m.Q(*q, s_rep, a_uni).view({B, n})},
        1);
    bellman = bellman + torch::mse_loss(qd, target);
    gap = gap + CqlPenalty(offset.defined() ? qs - offset : qs, qd) - log_count;
  }
  gap = gap / 2;
  torch::Tensor weight = torch::full({}, c.penalty);
  if (m.cql_log_weight) {
    // Dual ascent on the weight: it grows while the gap exceeds the target.
    const torch::Tensor w = torch::clamp_max(
        m.cql_log_weight->forward(torch::ones({1, 1})).exp().squeeze(), 1e6);
    LearnerState::Descend(*m.cql_weight_opt,
                          -w * (gap.detach() - c.target_gap));
    weight = w.detach();
  }
  // Twice the mean gap: the penalty on each of the two critics.
  const torch::Tensor q_loss = bellman + 2 * weight * (gap - c.target_gap);
  LearnerState::Descend(*m.q_opt, q_loss);
  torch::Tensor logp;
  const torch::Tensor ap = SamplePolicy(m, b.s, &logp);
  const torch::Tensor p_loss =
      m.step < c.policy_warmup
          ? (ent * logp - PlanLogProb(m.policy, b.s, b.a, m.cfg.net)).mean()
          : (ent * logp - torch::min(m.Q(m.q1, b.s, ap), m.Q(m.q2, b.s, ap)))
                .mean();
  LearnerState::Descend(*m.policy_opt, p_loss);
  m.UpdateQTargets();
  return {NAN, q_loss.item<double>(), p_loss.item<double>(), gap.item<double>(),
          weight.item<double>()};
}

}  // namespace d2tsc::rl
