// Helpers for code that subscribes to every topic generically (the web node's
// streams, the evaluation's per-run MCAP recorder): a type-erased owner of a typed
// Reader, and the stamp of any message (0 for those without stamp_ns).
#pragma once

#include <cstdint>
#include <utility>

#include "heed/core/transport.hpp"

namespace heed::transport {

struct ReaderHolderBase {
  virtual ~ReaderHolderBase() = default;
};
template <class T> struct ReaderHolder final : ReaderHolderBase {
  explicit ReaderHolder(Reader<T> r) : reader(std::move(r)) {}
  Reader<T> reader;
};

template <class T> std::int64_t stamp_of(const T& sample) {
  if constexpr (requires { sample.stamp_ns; }) {
    return sample.stamp_ns;
  } else {
    return 0;
  }
}

}  // namespace heed::transport
