#pragma once
// Depth noise along the rays, averaged out of an object's points before its box is measured.
//
// A stereo camera's error is in depth, that is along each pixel's ray (the D435's grows as z^2: about
// 8 mm at 1.5 m). Seen from above at 25-40 degrees, the rays through an object's front faces run
// mostly along the table, so that noise spreads the front faces' points towards and away from the
// camera, and the trimmed extent of the footprint (its 0.5 % quantile) sits two to three sigmas in
// front of the true near edge: 15-17 mm on the synthetic rooms at 1.2-2 m, which moved every box
// centre 7-11 mm towards the camera (docs/benchmarks.md, "In rooms"). Replacing each point's depth
// by a least-squares fit over the same object's pixels around it (keeping the point on its own ray)
// cuts that noise by about the square root of the pixels fitted, and leaves a flat face where it
// was: the fit is a plane in inverse depth over the pixel coordinates, which a flat face is exactly.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pose6d::estimate {

// pixels[i] (row-major index v * width + u on the full-resolution grid) holds points[i], a
// camera-frame point on that pixel's ray (the camera centre is the origin). Each point is scaled
// along its ray to the z that a least-squares plane 1/z = a + b u + c v through the points whose
// pixels lie in the (2 radius_px + 1)^2 window around its own gives at its pixel (their mean when
// fewer than 4 or collinear): only this object's points count, so neither the background past its
// silhouette nor the table under it is averaged in, and a one-sided window at the object's edge
// is not biased on a flat face. Points that are not finite or not in front of the camera (z <= 0)
// are neither moved nor counted. radius_px = 0 leaves the points as they are. Throws
// InvalidArgument when the two lists differ in length, width is 0, or radius_px is negative.
void smooth_along_rays(const std::vector<std::uint32_t>& pixels, std::uint32_t width, int radius_px,
                       std::vector<Eigen::Vector3f>& points);

// The same fit for the points listed in `selected` only (indices into points, any order, repeats
// allowed): returns points[selected[j]] smoothed, in selected's order, while every point of the
// object still counts in the windows. The box of the plane locator measures at most
// LocateParams::max_pose_points of an object's points; smoothing just those costs a 25-pixel sum
// each instead of a pass over the object's whole bounding rectangle. Throws InvalidArgument as
// smooth_along_rays does, and when an index in selected is not below points.size().
std::vector<Eigen::Vector3f> smoothed_along_rays(const std::vector<std::uint32_t>& pixels, std::uint32_t width,
                                                 int radius_px, const std::vector<Eigen::Vector3f>& points,
                                                 const std::vector<std::size_t>& selected);

}  // namespace pose6d::estimate
