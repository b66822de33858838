#pragma once
// numpy arrays <-> the library's types. Images leave the library without a copy (the array views
// the Image's buffer, which the array owns); arrays entering it are checked for dtype and shape and
// copied once, because the library's Image and PointCloud own their buffers (a point cloud is also a
// structure of arrays, so an N x 3 array must be split into x, y, z anyway).
#include <string>

#include <Eigen/Geometry>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::python {

namespace py = pybind11;

// `what` names the argument in the error: "depth must be a uint16 array of shape (H, W), got float64
// of shape (480, 640)" (InvalidArgument, i.e. pose6d.InvalidArgument, a ValueError).
DepthImage depth_from_numpy(const py::handle& array, const std::string& what);  // uint16 H x W
ColorImage color_from_numpy(const py::handle& array, const std::string& what);  // uint8 H x W x 3
Image<std::uint8_t> mask_from_numpy(const py::handle& array, const std::string& what);  // uint8 H x W
PointCloud cloud_from_numpy(const py::handle& points, const std::string& what);  // float32/64 N x 3, H x W x 3
// 4 x 4 with last row 0 0 0 1; a rotation (within 1e-6) unless !rigid: the metrics take the BOP ground
// truth as it is, and its rotations are not orthonormal to their last digits (io::kBopRotationTolerance).
Eigen::Isometry3d pose_from_numpy(const py::handle& matrix, const std::string& what, bool rigid = true);
Eigen::Matrix3d matrix3_from_numpy(const py::handle& matrix, const std::string& what);
Eigen::Vector3d vector3_from_numpy(const py::handle& vector, const std::string& what);

// Moves the image into the array that is returned: H x W for one channel, H x W x C otherwise.
py::array image_to_numpy(DepthImage&& image);
py::array image_to_numpy(ColorImage&& image);
// N x 3 float32 of x, y, z (NaN rows kept: an organised cloud keeps one row per pixel).
py::array_t<float> points_to_numpy(const PointCloud& cloud);
// H x W x 3 float32 of an organised cloud, N x 3 otherwise.
py::array_t<float> organised_points_to_numpy(const PointCloud& cloud);
// uint32 indices (points or pixels v * width + u).
py::array_t<std::uint32_t> indices_to_numpy(const std::vector<std::uint32_t>& indices);
// Indices into a cloud of n points: None = all, else 1-D integers, each < n (InvalidArgument).
std::vector<std::uint32_t> indices_from_numpy(const py::handle& indices, std::size_t n, const std::string& what);
// N x 3 uint8 of r, g, b, or None without colours.
py::object colors_to_numpy(const PointCloud& cloud);
py::array_t<double> pose_to_numpy(const Eigen::Isometry3d& pose);  // 4 x 4 float64
py::array_t<double> matrix_to_numpy(const Eigen::MatrixXd& matrix);

}  // namespace pose6d::python
