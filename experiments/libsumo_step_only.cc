// The floor of any libsumo recorder: SUMO stepped through libsumo with
// nothing read, for BENCHMARKS.md's comparison with the plain sumo binary.
// Build: g++ -O2 experiments/libsumo_step_only.cc -o /tmp/step_only -lsumocpp
// Run:   /tmp/step_only CFG.sumocfg
#include <libsumo/libsumo.h>

int main(int argc, char** argv) {
  if (argc != 2) return 64;
  libsumo::Simulation::start({"sumo", "-c", argv[1], "--no-step-log", "true",
                              "--no-warnings", "true", "--duration-log.disable",
                              "true"});
  while (libsumo::Simulation::getMinExpectedNumber() > 0)
    libsumo::Simulation::step();
  libsumo::Simulation::close();
}
