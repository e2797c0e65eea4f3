# heed::mcap: the MCAP file reader and writer (recordings, the evaluation's trial
# logs, replay). Written by hand: Debian packages no MCAP library for C++. Plain C++
# and zstd (compressed chunks, libzstd-dev); no Beast, no transport. heed::core only
# for heed::Status, the one error convention.
find_library(HEED_ZSTD_LIBRARY zstd REQUIRED)
heed_library(NAME mcap
  SOURCES src/mcap.cpp
  PUBLIC_DEPS heed::core
  PRIVATE_DEPS ${HEED_ZSTD_LIBRARY})
