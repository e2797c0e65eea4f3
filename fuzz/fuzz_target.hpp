// The one entry point every heed fuzz target defines (libFuzzer's), declared here so
// that the same target builds against libFuzzer (-fsanitize=fuzzer, HEED_FUZZ) and
// against regression_main.cpp, which replays the corpus and the saved crashes as an
// ordinary test in every build.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
