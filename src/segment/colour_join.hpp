#pragma once
// The colour rule of the surface-break split (SurfaceBreakParams::join_same_colour): pieces of one
// cluster that the crease cut apart are joined again when the colours on either side of their
// shared boundary agree. Called by surface_breaks.cpp on its pixel grid. Not installed.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/cluster.hpp"

namespace pose6d::segment::detail {

// The split's pixel grid: the clustered points by position (0..count-1), each with its pixel and
// cluster, and the position at each pixel.
struct PieceGrid {
  const std::int32_t* position_at = nullptr;  // per pixel of the cloud: its position, -1 for none
  const std::int32_t* cluster = nullptr;      // per position: its cluster
  const std::uint32_t* point = nullptr;       // per position: its index in the cloud
  const std::int32_t* uv = nullptr;           // per position: u, v (interleaved)
  const float* xyz = nullptr;                 // per position: x, y, z (interleaved), metres
  int width = 0, height = 0;
  std::size_t count = 0;
  float max_gap2_m2 = 0;  // 4-neighbours farther apart than this are not touching (max_gap_m^2)
};

// Joins pieces whose colours agree across their boundary (SurfaceBreakParams, join_*): `piece`
// holds each position's piece in [0, piece_count) and on return the smallest piece id of its
// joined set. Only pieces of one cluster that touch (4-adjacent pixels within max_gap), and pieces
// across a hole in the depth (join_hole_px, join_max_hole_m), are judged.
// Needs cloud.has_color(); the caller checks.
void join_pieces_by_colour(const PointCloud& cloud, const PieceGrid& grid, const SurfaceBreakParams& params,
                           std::size_t piece_count, std::vector<std::int32_t>& piece);

}  // namespace pose6d::segment::detail
