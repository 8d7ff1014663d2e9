// compile's checks for design A (all slots of its truth, robot C planned on the cell with
// the sewing arms at 0.75 m), primitives from the synthesiser's nominal paths: reading the
// inputs, and compileProgram (IK along every reference, several starts per path).
#include <benchmark/benchmark.h>

#include "program/compile.hpp"
#include "program/io.hpp"
#include "program/program_fixtures.hpp"

namespace {

using namespace stentsew;

void BM_CompileDesignA(benchmark::State& state) {
  const auto& f = stentsew::testing::designAFixture();
  for (auto _ : state) {
    const program::CompileResult r = program::compileProgram(f.inputs);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.program.stitches.size());
  }
}
BENCHMARK(BM_CompileDesignA)->Unit(benchmark::kMillisecond);

void BM_ReadCompileInputs(benchmark::State& state) {
  const auto& f = stentsew::testing::designAFixture();
  for (auto _ : state) {
    const program::CompileInputs in =
        program::loadCompileInputs(f.dir + "/A.plan.yaml", f.dir + "/primitives.yaml", f.cell_file);
    benchmark::DoNotOptimize(in.plan.slots.size());
  }
}
BENCHMARK(BM_ReadCompileInputs)->Unit(benchmark::kMillisecond);

void BM_WriteAndReadProgram(benchmark::State& state) {
  const program::CompileResult r = program::compileProgram(stentsew::testing::designAFixture().inputs);
  for (auto _ : state) {
    const program::Program p = program::parseProgram(program::programToYaml(r.program), "mem.yaml");
    benchmark::DoNotOptimize(p.stitches.size());
  }
}
BENCHMARK(BM_WriteAndReadProgram)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
