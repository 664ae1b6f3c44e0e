// Any bytes handed to the recording reader (through libsndfile) are read block by block or
// rejected with a WavError naming the file; never a crash or a read past the data.
#include <usbl/dsp/wav_io.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/usbl_fuzz_wav_" + std::to_string(::getpid()) + ".wav";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    usbl::dsp::WavReader reader(path);
    if (reader.channel_count() > 64) return 0;  // a real array has a handful of channels
    std::vector<float> block(static_cast<std::size_t>(reader.channel_count()) * 1024);
    // Bounded: at most 64 blocks of 1024 frames per input keeps each run fast.
    for (int k = 0; k < 64; ++k) {
      if (reader.read(block) == 0) break;
    }
  } catch (const usbl::dsp::WavError&) {
  }
  return 0;
}
