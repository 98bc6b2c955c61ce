// libFuzzer target: pipeline files (pipeline/pipeline.h ParsePipeline, then the checks
// that need no other file: variables, references, substitution).
#include "fuzz_support.h"
#include "pipeline/pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  fuzz::ExpectCleanParse("pipeline", [&] {
    const Pipeline p = ParsePipeline(yaml, "fuzz.yaml");
    PipelineSettings s;
    s.run_dir = fuzz::Scratch() / "run";
    ResolvePipeline(p, s);
  });
  return 0;
}
