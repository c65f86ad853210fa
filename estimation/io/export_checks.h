// ExportChecks: the common mistakes of a field export, caught after the
// rows are read and before anything is fitted, each with an error that says
// what was found and what was expected (a silent run that fits nothing, or
// fits the wrong thing, is worse than a stop):
//  - a file with a header and no rows, or whose rows were all or mostly
//    rejected (the reason most rows were rejected is named);
//  - count timestamps whose step is not the intersection's count interval
//    (milliseconds give a step 1000 times too long);
//  - flow intervals that are not the intersection's flow interval (900-s
//    totals read as 300-s flows);
//  - a lane with counts but no flows, or flows but no counts (its
//    lane-cycles would silently drop out of the rewards).
#ifndef D2TSC_ESTIMATION_IO_EXPORT_CHECKS_H_
#define D2TSC_ESTIMATION_IO_EXPORT_CHECKS_H_

#include "estimation/io/detector_log.h"
#include "estimation/io/intersection.h"
#include "estimation/io/reject_log.h"

namespace d2tsc {

// Throws InputError naming the file and the problem.
void CheckDetectorExport(const Intersection& intersection,
                         const DetectorLog& log,
                         const DetectorLogSummary& summary,
                         const RejectLog& rejects,
                         const DetectorLogOptions& options);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_IO_EXPORT_CHECKS_H_
