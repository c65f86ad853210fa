// EngineeringSection: the report's HCM measures, read from an infer run's
// performance.csv (estimation/engineering): the day per intersection,
// approach and lane, and the intersection and approaches hour by hour
// (control delay s/veh, level of service, v/c, 50th/95th-percentile queue
// over cycles, vehicle-hours of delay, clock times), with a plot of the
// hourly control delay.
#ifndef D2TSC_ESTIMATION_REPORT_ENGINEERING_SECTION_H_
#define D2TSC_ESTIMATION_REPORT_ENGINEERING_SECTION_H_

#include <string>

namespace d2tsc {

// <section id="engineering">; throws InputError naming file, line, column
// and value for a malformed performance.csv.
std::string EngineeringSection(const std::string& performance_csv);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_REPORT_ENGINEERING_SECTION_H_
