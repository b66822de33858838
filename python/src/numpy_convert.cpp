#include "numpy_convert.hpp"

#include <cstring>
#include <memory>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::python {

namespace {

std::string describe(const py::handle& object) {
  if (!py::isinstance<py::array>(object)) return std::string(py::str(py::type::of(object).attr("__name__")));
  const auto array = py::reinterpret_borrow<py::array>(object);
  std::string shape = "(";
  for (py::ssize_t k = 0; k < array.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(array.shape(k));
  if (array.ndim() == 1) shape += ",";
  return std::string(py::str(array.dtype())) + " of shape " + shape + ")";
}

// The array as C-contiguous T when its dtype is exactly T and it has `ndim` dimensions (a copy only
// when it is not contiguous); otherwise InvalidArgument. No silent casts: a float depth in metres
// read as uint16 would be a wrong pose, not an error.
template <typename T>
py::array_t<T, py::array::c_style> checked(const py::handle& object, int ndim, const std::string& what,
                                            const std::string& expected) {
  if (!py::isinstance<py::array>(object) || !py::reinterpret_borrow<py::array>(object).dtype().is(py::dtype::of<T>()) ||
      py::reinterpret_borrow<py::array>(object).ndim() != ndim) {
    throw InvalidArgument(what + " must be " + expected + ", got " + describe(object));
  }
  return py::array_t<T, py::array::c_style>::ensure(object);
}

template <typename T>
Image<T> image_from(const py::handle& object, int channels, const std::string& what, const std::string& expected) {
  const auto array = checked<T>(object, channels == 1 ? 2 : 3, what, expected);
  if (channels != 1 && array.shape(2) != channels) throw InvalidArgument(what + " must be " + expected + ", got " + describe(object));
  // One pass over the pixels: the buffer is made from the array's (Image(w, h) would zero it first,
  // a second pass over the 600 kB of a 640x480 depth).
  Image<T> image;
  image.width = static_cast<int>(array.shape(1));
  image.height = static_cast<int>(array.shape(0));
  image.channels = channels;
  image.data.assign(array.data(), array.data() + array.size());
  return image;
}

template <typename T>
py::array image_array(Image<T>&& image) {
  auto* owned = new Image<T>(std::move(image));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Image<T>*>(p); });
  std::vector<py::ssize_t> shape = {owned->height, owned->width};
  if (owned->channels != 1) shape.push_back(owned->channels);
  return py::array_t<T>(shape, owned->data.data(), free_when_done);
}

}  // namespace

DepthImage depth_from_numpy(const py::handle& array, const std::string& what) {
  return image_from<std::uint16_t>(array, 1, what, "a uint16 array of shape (H, W)");
}

ColorImage color_from_numpy(const py::handle& array, const std::string& what) {
  return image_from<std::uint8_t>(array, 3, what, "a uint8 array of shape (H, W, 3) in R, G, B order");
}

Image<std::uint8_t> mask_from_numpy(const py::handle& array, const std::string& what) {
  return image_from<std::uint8_t>(array, 1, what, "a uint8 array of shape (H, W)");
}

PointCloud cloud_from_numpy(const py::handle& points, const std::string& what) {
  const std::string expected = "a float32 or float64 array of shape (N, 3) or, organised, (H, W, 3)";
  const int ndim = py::isinstance<py::array>(points) ? static_cast<int>(py::reinterpret_borrow<py::array>(points).ndim()) : 0;
  PointCloud cloud;
  const auto fill = [&](auto array) {
    if (array.shape(ndim - 1) != 3) throw InvalidArgument(what + " must be " + expected + ", got " + describe(points));
    const auto n = static_cast<std::size_t>(array.size() / 3);
    cloud.resize(n);
    const auto* p = array.data();
    for (std::size_t i = 0; i < n; ++i) {
      cloud.x[i] = static_cast<float>(p[3 * i]);
      cloud.y[i] = static_cast<float>(p[3 * i + 1]);
      cloud.z[i] = static_cast<float>(p[3 * i + 2]);
    }
    if (ndim == 3) {  // one point per pixel, row-major: index = v * width + u
      cloud.width = static_cast<std::uint32_t>(array.shape(1));
      cloud.height = static_cast<std::uint32_t>(array.shape(0));
    }
  };
  if (ndim != 2 && ndim != 3) throw InvalidArgument(what + " must be " + expected + ", got " + describe(points));
  if (py::reinterpret_borrow<py::array>(points).dtype().is(py::dtype::of<double>())) {
    fill(checked<double>(points, ndim, what, expected));
  } else {
    fill(checked<float>(points, ndim, what, expected));
  }
  return cloud;
}

Eigen::Isometry3d pose_from_numpy(const py::handle& matrix, const std::string& what, bool rigid) {
  const std::string expected = "a float64 array of shape (4, 4), a rigid transform";
  const auto array = checked<double>(matrix, 2, what, expected);
  if (array.shape(0) != 4 || array.shape(1) != 4) throw InvalidArgument(what + " must be " + expected + ", got " + describe(matrix));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = array.at(r, c);
  if (!m.allFinite() || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1) || (rigid && !is_rotation(m.topLeftCorner<3, 3>()))) {
    throw InvalidArgument(what + (rigid ? " must be a rigid transform (a rotation, a translation and the last row 0 0 0 1)"
                                         : " must be finite with the last row 0 0 0 1"));
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.matrix() = m;
  return pose;
}

Eigen::Matrix3d matrix3_from_numpy(const py::handle& matrix, const std::string& what) {
  const auto array = checked<double>(matrix, 2, what, "a float64 array of shape (3, 3)");
  if (array.shape(0) != 3 || array.shape(1) != 3) throw InvalidArgument(what + " must be a float64 array of shape (3, 3), got " + describe(matrix));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = array.at(r, c);
  return m;
}

Eigen::Vector3d vector3_from_numpy(const py::handle& vector, const std::string& what) {
  const auto array = checked<double>(vector, 1, what, "a float64 array of shape (3,)");
  if (array.shape(0) != 3) throw InvalidArgument(what + " must be a float64 array of shape (3,), got " + describe(vector));
  return {array.at(0), array.at(1), array.at(2)};
}

py::array image_to_numpy(DepthImage&& image) { return image_array(std::move(image)); }
py::array image_to_numpy(ColorImage&& image) { return image_array(std::move(image)); }

py::array_t<float> points_to_numpy(const PointCloud& cloud) {
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  float* p = out.mutable_data();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    p[3 * i] = cloud.x[i];
    p[3 * i + 1] = cloud.y[i];
    p[3 * i + 2] = cloud.z[i];
  }
  return out;
}

py::array_t<float> organised_points_to_numpy(const PointCloud& cloud) {
  py::array_t<float> points = points_to_numpy(cloud);
  if (!cloud.is_organised()) return points;
  return points.reshape({static_cast<py::ssize_t>(cloud.height), static_cast<py::ssize_t>(cloud.width), py::ssize_t{3}});
}

py::array_t<std::uint32_t> indices_to_numpy(const std::vector<std::uint32_t>& indices) {
  py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(indices.size()));
  if (!indices.empty()) std::memcpy(out.mutable_data(), indices.data(), indices.size() * sizeof(std::uint32_t));
  return out;
}

std::vector<std::uint32_t> indices_from_numpy(const py::handle& indices, std::size_t n, const std::string& what) {
  std::vector<std::uint32_t> out;
  if (indices.is_none()) {
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint32_t>(i);
    return out;
  }
  const auto array = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(indices);
  if (!array || array.ndim() != 1) throw InvalidArgument(what + " must be a 1-D array of point indices, got " + describe(indices));
  out.reserve(static_cast<std::size_t>(array.shape(0)));
  for (py::ssize_t k = 0; k < array.shape(0); ++k) {
    const long long i = array.at(k);
    if (i < 0 || static_cast<std::size_t>(i) >= n) {
      throw InvalidArgument(what + "[" + std::to_string(k) + "] = " + std::to_string(i) + " is not a point index (the cloud has " +
                            std::to_string(n) + " points)");
    }
    out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

py::object colors_to_numpy(const PointCloud& cloud) {
  if (!cloud.has_color()) return py::none();
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  std::uint8_t* p = out.mutable_data();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    p[3 * i] = red(cloud.rgba[i]);
    p[3 * i + 1] = green(cloud.rgba[i]);
    p[3 * i + 2] = blue(cloud.rgba[i]);
  }
  return std::move(out);
}

py::array_t<double> pose_to_numpy(const Eigen::Isometry3d& pose) { return matrix_to_numpy(pose.matrix()); }

py::array_t<double> matrix_to_numpy(const Eigen::MatrixXd& matrix) {
  py::array_t<double> out({static_cast<py::ssize_t>(matrix.rows()), static_cast<py::ssize_t>(matrix.cols())});
  auto view = out.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r)
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) view(r, c) = matrix(r, c);
  return out;
}

}  // namespace pose6d::python
