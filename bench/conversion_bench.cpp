// conversion_bench: the cost of the IDL <-> domain layer (with validation)
// per message, which every sample of the system pays on each end.
#include <benchmark/benchmark.h>

#include "avp/dds/conversion.hpp"
#include "avp/premises/premises_loader.hpp"

namespace {

avp::CarStatus status(int trajectory_states) {
  avp::CarStatus s;
  s.car_id = "car-12";
  s.state = {1, {20.0, 8.5, 0.3, 1.2, -0.05}};
  s.mission = avp::MissionState::kDriving;
  s.place_id = "B07";
  s.trajectory.assign(trajectory_states, s.state);
  return s;
}

void CarStatusToIdl(benchmark::State& state) {
  const avp::CarStatus s = status(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(avp::dds::toIdl(s));
}
BENCHMARK(CarStatusToIdl)->Arg(0)->Arg(20);

void CarStatusFromIdl(benchmark::State& state) {
  const avp_msg::CarStatus m = avp::dds::toIdl(status(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(avp::dds::fromIdl(m));
}
BENCHMARK(CarStatusFromIdl)->Arg(0)->Arg(20);

void CarStatusFromIdlWithPremises(benchmark::State& state) {
  static const avp::Premises premises = *avp::loadPremisesFile(AVP_DEFAULT_MAP);
  const avp_msg::CarStatus m = avp::dds::toIdl(status(static_cast<int>(state.range(0))));
  const avp::dds::ValidationContext context{&premises};
  for (auto _ : state) benchmark::DoNotOptimize(avp::dds::fromIdl(m, context));
}
BENCHMARK(CarStatusFromIdlWithPremises)->Arg(20);

void PremisesFromIdl(benchmark::State& state) {
  static const avp::Premises premises = *avp::loadPremisesFile(AVP_DEFAULT_MAP);
  const avp_msg::Premises m = avp::dds::toIdl(premises, 1);
  for (auto _ : state) benchmark::DoNotOptimize(avp::dds::fromIdl(m));
}
BENCHMARK(PremisesFromIdl);

}  // namespace

BENCHMARK_MAIN();
