"""infer's defaults, which the peer runs at (estimation/inference/
mh_sampler.h, copula_sampler.h, copula_proposal_options.h,
lane_cycle_fit.h). tests/peer_defaults_test.cc reads every constant
assigned a number here and fails where the C++ default differs, or where a
constant has no C++ counterpart in its table."""
import math

CHAINS = 4
ITERATIONS = 1000
ROUNDS = 3
WARMUP_FRACTION = 0.3
PER_ROUND = int(ITERATIONS * WARMUP_FRACTION) // ROUNDS
KEPT = ITERATIONS - ROUNDS * PER_ROUND
LAPLACE_INDEPENDENCE, LAPLACE_INFLATION, LAPLACE_BURN = 0.7, 1.2, 0.2
GLOBAL = 0.1
# A first attempt's kept draws, a rerun's, and the warm-up rounds'.
COPULA_INDEPENDENCE, RERUN_INDEPENDENCE = 0.97, 0.8
COPULA_GLOBAL, WARM_INDEPENDENCE, WARM_GLOBAL = 0.02, 0.9, 0.02
INFLATION, TAIL_SLOPE, OUTER, KNOTS = 1.1, 1.5, 2.0, 9
WIDE_SHARE, WIDE_FACTOR = 0.25, 2.0
RETRIES, RETRY_FACTOR = 2, 2.0
# The first look at a first attempt's kept draws, per chain; a rerun looks
# at the same share of its own.
EARLY_KEPT = 384
RHAT_THRESHOLD, MIN_ESS = 1.01, 400.0
LOG_SQRT_2PI = 0.91893853320467274178
WALK_SCALE = 2.38 / math.sqrt(3.0)
