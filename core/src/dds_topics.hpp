// Private to heed_core: the per-topic codecs between heed's C++ message structs and
// the C structs idlc generates from core/idl/heed.idl (conversions in dds_topics.cpp).
#pragma once

#include <cstddef>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include <dds/dds.h>

#include "heed/core/topics.hpp"

namespace heed::transport::dds_detail {

// Scratch memory for one write: the C sample points into the C++ sample's strings
// and vectors where the layouts agree, and into this arena where they do not
// (sequences of structs). reset() keeps the largest block, so a steady stream of
// writes stops allocating.
class Arena {
 public:
  template <class T> T* alloc(std::size_t count) {
    const std::size_t bytes = (count * sizeof(T) + 15) & ~std::size_t{15};
    if (bytes == 0) return nullptr;
    if (used_ + bytes > capacity_) grow(bytes);
    void* p = current_.get() + used_;
    used_ += bytes;
    std::memset(p, 0, bytes);
    return static_cast<T*>(p);
  }
  void reset() {
    old_.clear();
    used_ = 0;
  }

 private:
  void grow(std::size_t bytes) {
    if (current_) old_.push_back(std::move(current_));
    capacity_ = std::max(bytes, 2 * capacity_ + 4096);
    current_ = std::make_unique<std::byte[]>(capacity_);
    used_ = 0;
  }
  std::unique_ptr<std::byte[]> current_;
  std::vector<std::unique_ptr<std::byte[]>> old_;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
};

struct TopicCodec {
  const dds_topic_descriptor_t* descriptor;
  std::size_t c_size;
  // Fills the zeroed C sample `c` from the C++ sample `cpp`; `c` may point into
  // `cpp` and `arena` afterwards, so both must outlive the dds_write.
  void (*to_c)(const void* cpp, void* c, Arena& arena);
  // A default-constructed C++ sample of the topic's type.
  std::shared_ptr<void> (*make_cpp)();
  // Overwrites the C++ sample `cpp` with the C sample `c` (reuses its capacity).
  void (*from_c)(const void* c, void* cpp);
};

const TopicCodec& codec(Topic topic);

// The Cyclone domain instance of `domain_id` in this process, created with the XML of
// `config_file` by its first user and shared by every later one (whose file is then
// not read; `applied` says which one is in force). Every acquire is paired with a
// release; the last release deletes the domain. Throws std::runtime_error when the
// file cannot be read or Cyclone refuses it.
dds_entity_t acquire_domain(int domain_id, const std::filesystem::path& config_file,
                            std::filesystem::path* applied = nullptr);
void release_domain(int domain_id);

}  // namespace heed::transport::dds_detail
