// The file format of a precomputed costmap grid, and its checks.
//
// A grid file is what `heed costmaps build` writes and every process loads at start.
// It carries, besides the values, what they were computed from: a kind ("human_reach",
// "robot_reach", ...), the canonical text of every parameter that determines them
// (weights, tolerances, resolution, a fingerprint of the kinematic model) and a
// checksum over the whole file. Loading compares the kind and the parameter text with
// what the caller expects now: a file built with other parameters is Stale, a damaged
// or truncated one Corrupt, one of another format version WrongVersion. None of them
// is ever used silently: the caller rebuilds or refuses, with the message.
//
// Besides the inputs, `metadata` carries outputs of the build that lookups need (e.g.
// the raw-cost range a reachability grid was normalised with), as "key=value" lines.
//
// Layout (little endian): "HEEDGRID" | u32 version | u32 kind length | kind |
// u32 parameters length | parameters | u32 metadata length | metadata | f64 origin[3] | f64 resolution | i32 size[3] |
// f32 values[size] | u64 FNV-1a checksum of every preceding byte.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "heed/perception/grid.hpp"

namespace heed::perception {

inline constexpr std::uint32_t kGridFormatVersion = 1;

enum class GridFileStatus : std::uint8_t { Ok, Missing, Corrupt, WrongVersion, WrongKind, Stale, IoError };
const char* to_string(GridFileStatus status);

struct GridFileResult {
  GridFileStatus status = GridFileStatus::Ok;
  std::string message;  // names the file and what is wrong; empty when Ok
  bool ok() const { return status == GridFileStatus::Ok; }
};

struct GridFileContents {
  std::string kind;
  std::string parameters;
  std::string metadata;
  Grid3 grid;
};

[[nodiscard]] GridFileResult write_grid_file(const std::filesystem::path& file, const std::string& kind,
                                             const std::string& parameters, const Grid3& grid,
                                             const std::string& metadata = {});

// Reads and verifies a file. With `expected_kind` / `expected_parameters` non-empty,
// a mismatch is WrongKind / Stale (the message says which parameter differs).
[[nodiscard]] GridFileResult read_grid_file(const std::filesystem::path& file,
                                            const std::string& expected_kind,
                                            const std::string& expected_parameters,
                                            GridFileContents& out);

// FNV-1a 64-bit over bytes (also used to fingerprint models in parameter text).
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t seed = 0xcbf29ce484222325ULL);

}  // namespace heed::perception
