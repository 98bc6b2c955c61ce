// libFuzzer target: bag-of-words vocabulary files (place/vocabulary.h Vocabulary::Read).
#include "fuzz_support.h"
#include "place/vocabulary.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  using namespace inspectmap::place;
  const auto path = fuzz::InputFile("vocabulary.bin", data, size);
  fuzz::ExpectCleanParse("vocabulary", [&] { Vocabulary::Read(path); });
  return 0;
}
