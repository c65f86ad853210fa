"""The NumPy peer of infer's sampler and summaries (numpy_peer.py), one
module a stage: the dump's lane-cycles and the density, the copula, the
chains, and the summaries."""
import numpy as np

# -infinity and NaN are expected values here (absent mixture components,
# points outside a support), as in the C++.
np.seterr(all="ignore")
