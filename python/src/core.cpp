// pose6d core: the camera and the rotation / transform conventions (docs/architecture.md, "core").
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/core/camera.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/core/transform.hpp"

namespace pose6d::python {

void bind_core(py::module_& m) {
  py::class_<CameraIntrinsics> camera(m, "CameraIntrinsics",
                                      "Pinhole intrinsics, OpenCV frame (x right, y down, z forward). The defaults are "
                                      "the RealSense D435 at 640x480 ([PlaneIso]): fx = fy = 617.3, cx = 323.0, cy = 237.1.");
  def_keyword_init<CameraIntrinsics>(camera);
  camera.def_readwrite("fx", &CameraIntrinsics::fx, "focal length along x, pixels")
      .def_readwrite("fy", &CameraIntrinsics::fy, "focal length along y, pixels")
      .def_readwrite("cx", &CameraIntrinsics::cx, "principal point x, pixels")
      .def_readwrite("cy", &CameraIntrinsics::cy, "principal point y, pixels")
      .def_readwrite("width", &CameraIntrinsics::width, "image width, pixels (0 = unknown)")
      .def_readwrite("height", &CameraIntrinsics::height, "image height, pixels (0 = unknown)")
      .def_readwrite("depth_scale", &CameraIntrinsics::depth_scale, "millimetres per depth unit (BOP convention)")
      .def_static("realsense_d435", &CameraIntrinsics::realsense_d435, "The RealSense D435 default (640x480).")
      .def_property_readonly("K", [](const CameraIntrinsics& c) { return matrix_to_numpy(c.K()); },
                             "The 3x3 camera matrix, float64.")
      .def("metres_per_unit", &CameraIntrinsics::metres_per_unit, "Metres per raw depth unit.")
      .def("validate", &CameraIntrinsics::validate, "Raises InvalidArgument naming the first bad field.")
      .def("__repr__", [](const CameraIntrinsics& c) {
        return "CameraIntrinsics(fx=" + std::to_string(c.fx) + ", fy=" + std::to_string(c.fy) + ", cx=" +
               std::to_string(c.cx) + ", cy=" + std::to_string(c.cy) + ", width=" + std::to_string(c.width) +
               ", height=" + std::to_string(c.height) + ", depth_scale=" + std::to_string(c.depth_scale) + ")";
      });

  // Rotations: Euler X-Y-Z R = Rx(phi) Ry(theta) Rz(psi) ([PointNetGrasp] eq. 2.5), quaternions
  // (w, x, y, z) ([Deep3DPose] eq. 3.15).
  m.def("rotation_from_euler_xyz",
        [](double phi, double theta, double psi) { return matrix_to_numpy(rotation_from_euler_xyz({phi, theta, psi})); },
        py::arg("phi"), py::arg("theta"), py::arg("psi"),
        "R = Rx(phi) Ry(theta) Rz(psi), radians ([PointNetGrasp] eq. 2.5); a 3x3 float64 array.");
  m.def("euler_xyz_from_rotation",
        [](const py::handle& R) {
          const EulerXYZ e = euler_xyz_from_rotation(matrix3_from_numpy(R, "R"));
          return py::make_tuple(e.phi, e.theta, e.psi);
        },
        py::arg("R"), "(phi, theta, psi) in radians of a rotation matrix, theta in [-pi/2, pi/2].");
  m.def("rotation_from_quaternion",
        [](const py::handle& q) {
          const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(q);
          if (!a || a.ndim() != 1 || a.shape(0) != 4) throw InvalidArgument("q must be 4 numbers (w, x, y, z)");
          return matrix_to_numpy(rotation_from_quaternion({a.at(0), a.at(1), a.at(2), a.at(3)}));
        },
        py::arg("q"), "The rotation of a quaternion (w, x, y, z) ([Deep3DPose] eq. 3.15), normalised first.");
  m.def("quaternion_from_rotation",
        [](const py::handle& R) { return matrix_to_numpy(quaternion_from_rotation(matrix3_from_numpy(R, "R")).transpose()).attr("ravel")(); },
        py::arg("R"), "The unit quaternion (w, x, y, z) of a rotation matrix, w >= 0.");
  m.def("make_isometry",
        [](const py::handle& R, const py::handle& t) {
          return pose_to_numpy(make_isometry(matrix3_from_numpy(R, "R"), vector3_from_numpy(t, "t")));
        },
        py::arg("R"), py::arg("t"), "The 4x4 transform [R t; 0 1] (float64).");
  m.def("rotation_distance",
        [](const py::handle& a, const py::handle& b) {
          return rotation_distance(pose_from_numpy(a, "a", false), pose_from_numpy(b, "b", false));
        },
        py::arg("a"), py::arg("b"), "The angle between the rotations of two 4x4 poses, radians.");
  m.def("translation_distance",
        [](const py::handle& a, const py::handle& b) {
          return translation_distance(pose_from_numpy(a, "a", false), pose_from_numpy(b, "b", false));
        },
        py::arg("a"), py::arg("b"), "The distance between the translations of two 4x4 poses, metres.");
}

}  // namespace pose6d::python
