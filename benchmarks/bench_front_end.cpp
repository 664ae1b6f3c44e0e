// Front-end throughput (issue 3): the matched-filter bank per block and the whole
// PingProcessor on 10 s of 4-channel 96 kHz noise with two transponders. Real-time factor =
// audio seconds / processing seconds (items_per_second counts frames).
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/positioning/config.hpp>
#include <usbl/positioning/ping_processor.hpp>

#include <benchmark/benchmark.h>

#include <complex>
#include <random>
#include <vector>

namespace {

using namespace usbl;

const char* kConfig = R"(sound_speed_mps: 1500.0
array:
  elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.010
  - id: T2
    reply: {type: cw, f_hz: 28000, duration_s: 0.004}
    turnaround_s: 0.010
pings: {first_s: 0.05, interval_s: 1.0}
)";

std::vector<float> noise(std::size_t n) {
  std::mt19937 rng(1);
  std::normal_distribution<float> normal(0.0f, 0.01f);
  std::vector<float> v(n);
  for (auto& x : v) x = normal(rng);
  return v;
}

void BM_MatchedFilterBlock(benchmark::State& state) {
  const auto config = positioning::parse_system_config(kConfig, "bench");
  std::vector<dsp::ReplySpec> replies{config.transponders[0].reply, config.transponders[1].reply};
  dsp::MatchedFilterBank bank(replies, 96000.0, static_cast<std::size_t>(state.range(0)));
  const auto input = noise(bank.fft_size());
  std::vector<std::vector<std::complex<float>>> out(2, std::vector<std::complex<float>>(bank.hop_samples()));
  std::vector<std::span<std::complex<float>>> spans{out[0], out[1]};
  for (auto _ : state) {
    bank.process(input, spans);
    benchmark::DoNotOptimize(out[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(bank.hop_samples()));
}
BENCHMARK(BM_MatchedFilterBlock)->Arg(4096)->Arg(8192)->Arg(16384)->Arg(65536);

void BM_PingProcessor10s(benchmark::State& state) {
  const auto config = positioning::parse_system_config(kConfig, "bench");
  const std::int64_t frames = 10 * 96000;
  const auto samples = noise(static_cast<std::size_t>(frames) * 4);
  for (auto _ : state) {
    positioning::PingProcessor processor(config, 96000.0, 4, frames);
    processor.push(samples);
    benchmark::DoNotOptimize(processor.finish());
  }
  state.SetItemsProcessed(state.iterations() * frames);
}
BENCHMARK(BM_PingProcessor10s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
