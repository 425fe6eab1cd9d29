// The sizes bcid refuses to read: inputs past them would exhaust memory before any check ran.
#pragma once

#include <bcid/core/types.hpp>

#include <cstdint>

namespace bcid {

/// Largest mesh, surface or point-cloud file read (bytes): 4 GiB.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{4} << 30;

/// Largest JSON configuration read (bytes): 64 MiB.
inline constexpr std::uintmax_t kMaxJsonFileBytes = std::uintmax_t{64} << 20;

/// Deepest nesting of arrays and objects in a JSON configuration.
inline constexpr int kMaxJsonDepth = 64;

/// Most points (nodes, vertices) a mesh, surface or point-cloud file may declare: 20 million.
inline constexpr Index kMaxInputPoints = 20'000'000;

/// Most cells (tets, triangles, other cells) a mesh or surface file may declare: 50 million.
inline constexpr Index kMaxInputCells = 50'000'000;

/// Most components of one array in a mesh file (9 for a tensor; generous for named arrays).
inline constexpr Index kMaxArrayComponents = 1024;

/// Largest ratio of declared data to file size accepted for compressed VTK XML data (zlib
/// reaches about 1000:1, LZMA on constant data a few thousand).
inline constexpr Index kMaxCompressionRatio = 8192;

}  // namespace bcid
