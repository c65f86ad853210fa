#!/usr/bin/env python3
"""Writes estimation/uncertainty/interval_calibration_default.cc from the
interval_calibration.json that `d2tsc validate --fit-intervals` wrote on the
training days (experiments/accuracy.sh). Full precision (repr), so the
built-in default predicts what the JSON does.

Usage: experiments/calibration_to_cc.py interval_calibration.json > \
         estimation/uncertainty/interval_calibration_default.cc
       experiments/calibration_to_cc.py --ceres interval_calibration.json > \
         estimation/uncertainty/interval_calibration_ceres_default.cc
(--ceres: the calibration of the Ceres point estimates, `infer --method
ceres` on the same days, IntervalCalibration::DefaultCeres.)
"""
import json
import sys

HEADER = """\
// The default interval calibration{what}: fitted by
//   d2tsc validate ... --fit-intervals FILE
// on the training days of ACCURACY.md (experiments/accuracy.sh: seed 1,
// days 1-6, balance/webster/fixed at demand 0.8-1.3), default model and
// options{how}; z's quantiles from each day's residuals standardised by
// the fit without that day. Never fitted on a test day. Written by
// experiments/calibration_to_cc.py from that FILE.
#include "estimation/uncertainty/interval_calibration.h"

namespace d2tsc {{

IntervalCalibration IntervalCalibration::{name}() {{
  // quantity, class, floor, slope, z at kPredictiveLevels, training rows.
  IntervalCalibration c;
"""
FOOTER = """\
  return c;
}

}  // namespace d2tsc
"""


def main(path, ceres):
    with open(path) as f:
        cal = json.load(f)
    out = [HEADER.format(
        what=" of the Ceres point estimates" if ceres else "",
        how=", --method ceres" if ceres else "",
        name="DefaultCeres" if ceres else "Default")]
    for c in cal["classes"]:
        if len(c["z"]) != 9:
            sys.exit(f"{path}: class {c['class']}: {len(c['z'])} quantiles, expected 9")
        z = ", ".join(repr(float(v)) for v in c["z"])
        out.append(f'  c.Add({{"{c["quantity"]}", "{c["class"]}", '
                   f'{float(c["floor"])!r}, {float(c["slope"])!r},\n'
                   f'         {{{z}}},\n         {int(c["n"])}}});\n')
    out.append(FOOTER)
    sys.stdout.write("".join(out))


if __name__ == "__main__":
    args = sys.argv[1:]
    ceres = args[:1] == ["--ceres"]
    if ceres:
        args = args[1:]
    if len(args) != 1:
        sys.exit(__doc__)
    main(args[0], ceres)
