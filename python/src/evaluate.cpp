// pose6d evaluate: the pose errors of one estimate and the BOP evaluation of a results CSV.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/evaluate/report.hpp"
#include "pose6d/model/model_database.hpp"

namespace pose6d::python {

namespace {

using namespace pose6d::evaluate;

using ModelError = double (*)(const Eigen::Isometry3d&, const Eigen::Isometry3d&, const model::ObjectModel&);

// error(T_est, T_gt, models, obj_id): the poses as numpy 4x4 (the ground truth as it is, see
// pose_from_numpy), the model found by id in the database.
void def_model_error(py::module_& m, const char* name, ModelError error, const char* doc) {
  m.def(
      name,
      [error](const py::handle& T_est, const py::handle& T_gt, const model::ModelDatabase& models, int obj_id) {
        return error(pose_from_numpy(T_est, "T_est", false), pose_from_numpy(T_gt, "T_gt", false), models.at(obj_id));
      },
      py::arg("T_est"), py::arg("T_gt"), py::arg("models"), py::arg("obj_id"), doc);
}

py::dict curve_dict(const RecallCurve& c) {
  py::dict d;
  d["thresholds"] = c.thresholds;
  d["recalls"] = c.recalls();
  d["average_recall"] = c.average_recall();
  d["targets"] = c.targets;
  return d;
}

}  // namespace

void bind_evaluate(py::module_& m) {
  def_model_error(m, "add_error", &add_error, "ADD ([Hinterstoisser12]): mean |T_est x - T_gt x| over the model's points, metres.");
  def_model_error(m, "adds_error", &adds_error, "ADD-S: mean closest-point distance, metres.");
  def_model_error(m, "add_s_error", &add_s_error, "ADD(-S): ADD-S for symmetric models, ADD otherwise, metres.");
  def_model_error(m, "mssd_error", &mssd_error, "MSSD (BOP19): max symmetry-aware surface distance, metres.");
  m.def(
      "mspd_error",
      [](const py::handle& T_est, const py::handle& T_gt, const CameraIntrinsics& camera, const model::ModelDatabase& models,
         int obj_id) {
        return mspd_error(pose_from_numpy(T_est, "T_est", false), pose_from_numpy(T_gt, "T_gt", false), camera, models.at(obj_id));
      },
      py::arg("T_est"), py::arg("T_gt"), py::arg("camera"), py::arg("models"), py::arg("obj_id"),
      "MSPD (BOP19): max symmetry-aware projection distance, pixels.");
  m.def(
      "projection_error",
      [](const py::handle& T_est, const py::handle& T_gt, const CameraIntrinsics& camera, const model::ModelDatabase& models,
         int obj_id) {
        return projection_error(pose_from_numpy(T_est, "T_est", false), pose_from_numpy(T_gt, "T_gt", false), camera,
                                models.at(obj_id));
      },
      py::arg("T_est"), py::arg("T_gt"), py::arg("camera"), py::arg("models"), py::arg("obj_id"),
      "The 2D projection error, pixels, minimised over the symmetries.");
  m.def(
      "rotation_error_deg",
      [](const py::handle& R_est, const py::handle& R_gt) {
        return rotation_error_deg(matrix3_from_numpy(R_est, "R_est"), matrix3_from_numpy(R_gt, "R_gt"));
      },
      py::arg("R_est"), py::arg("R_gt"), "The angle of R_gt^T R_est, degrees in [0, 180].");
  m.def(
      "translation_error_m",
      [](const py::handle& t_est, const py::handle& t_gt) {
        return translation_error_m(vector3_from_numpy(t_est, "t_est"), vector3_from_numpy(t_gt, "t_gt"));
      },
      py::arg("t_est"), py::arg("t_gt"), "|t_est - t_gt|, metres.");

  py::class_<Scores>(m, "Scores", "One figure set, for one object (obj_id) or all (obj_id 0).")
      .def_readonly("obj_id", &Scores::obj_id)
      .def_readonly("targets", &Scores::targets)
      .def_readonly("estimates", &Scores::estimates)
      .def_property_readonly("mssd", [](const Scores& s) { return curve_dict(s.mssd); })
      .def_property_readonly("mspd", [](const Scores& s) { return curve_dict(s.mspd); })
      .def_property_readonly("vsd", [](const Scores& s) { return curve_dict(s.vsd); })
      .def_property_readonly("add_s", [](const Scores& s) { return curve_dict(s.add_s); })
      .def_readonly("add_s_accuracy", &Scores::add_s_accuracy)
      .def_readonly("cm_deg_accuracy", &Scores::cm_deg_accuracy)
      .def_readonly("adds_auc", &Scores::adds_auc)
      .def_readonly("median_rotation_deg", &Scores::median_rotation_deg)
      .def_readonly("median_translation_m", &Scores::median_translation_m);
  py::class_<Evaluation>(m, "Evaluation", "A results CSV scored against a BOP dataset (the BOP toolkit's figures and more).")
      .def_readonly("dataset_root", &Evaluation::dataset_root)
      .def_readonly("results_path", &Evaluation::results_path)
      .def_readonly("bop19_average_recall_mssd", &Evaluation::bop19_average_recall_mssd)
      .def_readonly("bop19_average_recall_mspd", &Evaluation::bop19_average_recall_mspd)
      .def_readonly("bop19_average_recall_vsd", &Evaluation::bop19_average_recall_vsd, "None when VSD is not computed")
      .def_readonly("bop19_average_recall", &Evaluation::bop19_average_recall, "None without VSD")
      .def_readonly("bop19_average_time_per_image", &Evaluation::bop19_average_time_per_image)
      .def_readonly("vsd_reason", &Evaluation::vsd_reason)
      .def_readonly("overall", &Evaluation::overall)
      .def_readonly("per_object", &Evaluation::per_object)
      .def_readonly("rows", &Evaluation::rows)
      .def_readonly("rows_evaluated", &Evaluation::rows_evaluated)
      .def_readonly("warnings", &Evaluation::warnings)
      .def("summary_table", [](const Evaluation& e) { return summary_table(e); }, "The table `pose6d eval` prints.")
      .def(
          "write_report",
          [](const Evaluation& e, const std::string& out_dir) {
            ReportFiles files;
            {
              py::gil_scoped_release release;
              files = write_report(e, out_dir);
            }
            py::dict d;
            d["scores_json"] = files.scores_json;
            d["report_md"] = files.report_md;
            d["plots"] = files.plots;
            return d;
          },
          py::arg("out_dir"), "Writes scores.json, report.md and the PNG plots: {scores_json, report_md, plots}.");

  m.def(
      "evaluate_bop",
      [](const std::string& dataset, const std::string& results, const std::string& split, const std::string& targets,
         double visib_gt_min) {
        EvaluationParams params;
        params.split = split;
        params.targets_path = targets;
        params.visib_gt_min = visib_gt_min;
        py::gil_scoped_release release;
        const EvaluationData data = load_evaluation_data(dataset, params);
        return evaluate_results(data, read_result_rows(results));
      },
      py::arg("dataset"), py::arg("results"), py::arg("split") = "test", py::arg("targets") = "",
      py::arg("visib_gt_min") = -1.0,
      "Scores a BOP results CSV against a BOP dataset as `pose6d eval` does (targets default: "
      "<dataset>/test_targets_bop19.json): an Evaluation.");
}

}  // namespace pose6d::python
